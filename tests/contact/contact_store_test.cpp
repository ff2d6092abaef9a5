// The world's contact store: its Finder against a plain search, and its records' round trip.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

#include "cdem/contact/contact_store.h"

namespace cdem {
namespace {

// A store of `blocks` blocks, some of them empty, holding `pairs` distinct sorted pairs of
// particles below 200; every third contact has extras.
ContactStore randomStore(std::mt19937& rng, int blocks, int pairs) {
  std::uniform_int_distribution<int> id(0, 199);
  std::set<std::pair<int, int>> chosen;
  while (static_cast<int>(chosen.size()) < pairs) {
    const int a = id(rng), b = id(rng);
    if (a != b) chosen.emplace(std::min(a, b), std::max(a, b));
  }
  std::vector<std::pair<int, int>> sorted(chosen.begin(), chosen.end());
  // Cut points for the blocks, repeats allowed: those make empty blocks.
  std::uniform_int_distribution<int> cut(0, pairs);
  std::vector<int> cuts;
  for (int k = 0; k + 1 < blocks; ++k) cuts.push_back(cut(rng));
  cuts.push_back(0);
  cuts.push_back(pairs);
  std::sort(cuts.begin(), cuts.end());
  ContactStore store;
  for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
    StoreBlock& block = store.blocks().emplace_back();
    for (int j = cuts[k]; j < cuts[k + 1]; ++j) {
      StoredContact& c = block.contacts.emplace_back();
      c.a = sorted[static_cast<std::size_t>(j)].first;
      c.b = sorted[static_cast<std::size_t>(j)].second;
      c.overlap = j;  // a tag to check the answer by
      if (j % 3 == 0) {
        c.extras = static_cast<std::int32_t>(block.extras.size());
        block.extras.emplace_back().springDepth = j;
      }
    }
  }
  store.index();
  return store;
}

TEST(ContactStore, FinderAgreesWithAPlainSearch) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const int blocks = 1 + trial % 9, pairs = trial % 5 == 0 ? 0 : 5 + trial * 3;
    const ContactStore store = randomStore(rng, blocks, pairs);
    std::vector<const StoredContact*> all;
    store.forEach([&](const StoredContact& c, const ContactExtras*) { all.push_back(&c); });
    ASSERT_EQ(all.size(), store.size());
    // Ascending queries, from a random first key: half are stored pairs, half are not.
    std::uniform_int_distribution<int> id(0, 199);
    std::set<std::int64_t> queries;
    for (int q = 0; q < 60; ++q) {
      if (!all.empty() && q % 2 == 0)
        queries.insert(all[static_cast<std::size_t>(id(rng)) % all.size()]->key());
      else
        queries.insert(contactKey(id(rng), id(rng)));
    }
    const std::vector<std::int64_t> ordered(queries.begin(), queries.end());
    const std::size_t from = static_cast<std::size_t>(id(rng)) % ordered.size();
    ContactStore::Finder finder(store, ordered[from]);
    for (std::size_t q = from; q < ordered.size(); ++q) {
      const std::int64_t key = ordered[q];
      const StoredContact* expected = nullptr;
      for (const StoredContact* c : all)
        if (c->key() == key) expected = c;
      const StoredRef got = finder.find(key);
      ASSERT_EQ(got.contact, expected) << "trial " << trial << " key " << key;
      if (!expected) continue;
      const bool hasExtras = static_cast<int>(expected->overlap) % 3 == 0;
      ASSERT_EQ(got.extras != nullptr, hasExtras);
      if (hasExtras) {
        EXPECT_EQ(got.extras->springDepth, expected->overlap);
      }
    }
  }
}

TEST(ContactStore, RecordsSurviveTheSlimStore) {
  ContactRecord r;
  r.a = 3;
  r.b = 8;
  r.key = contactKey(3, 8);
  r.geometry.normal = Vec3(0, 0.6, 0.8);
  r.geometry.overlap = 1e-5;
  r.geometry.point = Vec3(1, 2, 3);
  r.geometry.featureA = FeatureKind::Face;
  r.geometry.featureB = FeatureKind::Segment;
  r.geometry.rocking = Mat3::Identity() * 2e-6;
  r.geometry.springDepth = 4e-6;
  r.tangentialSpring = Vec3(1e-6, 0, 0);
  r.rollingSpring = Vec3(0, 2e-7, 0);
  r.lastNormal = r.geometry.normal;
  r.force = Vec3(0.1, 0.2, 0.3);
  r.torqueA = Vec3(1e-3, 0, 0);
  r.torqueB = Vec3(0, 1e-3, 0);
  r.active = r.touching = true;
  StoreBlock block;
  block.append(r);
  ASSERT_EQ(block.extras.size(), 1u);
  const ContactRecord back = toRecord(block.contacts[0], &block.extras[0]);
  EXPECT_EQ(back.key, r.key);
  EXPECT_EQ(back.geometry.normal, r.geometry.normal);
  EXPECT_EQ(back.geometry.point, r.geometry.point);
  EXPECT_EQ(back.geometry.overlap, r.geometry.overlap);
  EXPECT_EQ(back.geometry.featureA, r.geometry.featureA);
  EXPECT_EQ(back.geometry.featureB, r.geometry.featureB);
  EXPECT_EQ(back.geometry.rocking, r.geometry.rocking);
  EXPECT_EQ(back.geometry.springDepth, r.geometry.springDepth);
  EXPECT_EQ(back.tangentialSpring, r.tangentialSpring);
  EXPECT_EQ(back.rollingSpring, r.rollingSpring);
  EXPECT_EQ(back.lastNormal, r.lastNormal);
  EXPECT_EQ(back.force, r.force);
  EXPECT_EQ(back.torqueA, r.torqueA);
  EXPECT_EQ(back.torqueB, r.torqueB);
  EXPECT_TRUE(back.active && back.touching);

  // A point contact with no rolling spring keeps no extras, and loses nothing by it.
  ContactRecord p = r;
  p.geometry.featureA = p.geometry.featureB = FeatureKind::Point;
  p.geometry.rocking.setZero();
  p.geometry.springDepth = -1;
  p.rollingSpring.setZero();
  StoreBlock slim;
  slim.append(p);
  EXPECT_TRUE(slim.extras.empty());
  const ContactRecord pb = toRecord(slim.contacts[0], nullptr);
  EXPECT_EQ(pb.geometry.featureA, FeatureKind::Point);
  EXPECT_EQ(pb.geometry.springDepth, -1.0);
  EXPECT_TRUE(pb.geometry.rocking.isZero(0.0));
  EXPECT_EQ(pb.force, p.force);

  // A pair apart that is skipped keeps its clearance, though nothing else needs extras.
  ContactRecord apart = p;
  apart.active = apart.touching = false;
  apart.clearance = 3.5e-4;
  StoreBlock skipped;
  skipped.append(apart);
  ASSERT_EQ(skipped.extras.size(), 1u);
  EXPECT_EQ(toRecord(skipped.contacts[0], &skipped.extras[0]).clearance, apart.clearance);
}

// The store's invariant, key order across its blocks, is checked where the checks are built
// in (debug and sanitizer builds): a store out of order stops the process, naming it.
TEST(ContactStoreDeathTest, RecordsOutOfKeyOrderBreakAnInvariant) {
#ifdef CDEM_CHECKS
  ContactStore store;
  StoreBlock& first = store.blocks().emplace_back();
  first.contacts.emplace_back().b = 5;
  StoreBlock& second = store.blocks().emplace_back();
  second.contacts.emplace_back().b = 3;  // (0, 3) after (0, 5)
  EXPECT_DEATH(store.index(), "cdem's invariant broken: first \\|\\| c.key\\(\\) > last");
#else
  GTEST_SKIP() << "a release build leaves the invariants' checks out";
#endif
}

}  // namespace
}  // namespace cdem
