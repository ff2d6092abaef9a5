// VtkSeriesWriter: the files of one frame, then the .pvd that lists all frames so far.
#include "cdem/io/vtk_output.h"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <system_error>

#include "cdem/io/atomic_file.h"
#include "cdem/io/vtk_frames.h"

namespace cdem::io {
namespace {

constexpr const char* kWallsFile = "walls.vtp";
constexpr const char* kShapesFile = "shapes.vtp";

// ParaView's convention for multi-part collections: the same part number at every
// timestep is one object whose file changes over time.
constexpr int kParticlesPart = 0;
constexpr int kContactsPart = 1;
constexpr int kWallsPart = 2;

}  // namespace

VtkSeriesWriter::VtkSeriesWriter(const std::string& directory, const std::string& name)
    : directory_(directory), name_(name) {
  if (name_.empty() || name_.find('/') != std::string::npos)
    throw Error(fmt::format("invalid series name '{}': it must be a plain file name", name_));
  if (!directory_.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(directory_, ec);
    if (ec)
      throw Error(fmt::format("cannot create the output directory '{}': {}", directory_,
                              ec.message()));
  }
  pvdPath_ = (std::filesystem::path(directory_) / (name_ + ".pvd")).string();
}

void VtkSeriesWriter::writeFrame(const World& world) {
  const auto inDir = [&](const std::string& file) {
    return (std::filesystem::path(directory_) / file).string();
  };
  // A second series in the same folder (a restarted run) gets its own frame files.
  const std::string prefix = name_ == "series" ? "" : name_ + "_";
  const bool compact = world.scene().outputSurfaces == SurfaceOutput::Compact;
  if (!wallsWritten_) {
    writeWalls(world);
    // The shapes do not change either; the script needs them and the .pvd's name.
    if (compact) {
      writeShapesVtp(inDir(kShapesFile), world.shapes());
      writeFileAtomic(inDir(prefix + "view.py"), paraviewViewScript(name_ + ".pvd"));
    }
  }
  const double t = world.time();
  // Moving walls are drawn where they are, a file a frame.
  const bool wallsMove = std::any_of(world.scene().meshWalls.begin(), world.scene().meshWalls.end(),
                                     [](const WallDef& w) { return w.motion.moving(); });
  const std::string wallsFile = wallsMove ? fmt::format("{}walls_{:06d}.vtp", prefix, frame_) : kWallsFile;
  const std::string particlesFile = fmt::format("{}particles_{:06d}.vtp", prefix, frame_);
  const std::string contactsFile = fmt::format("{}contacts_{:06d}.vtp", prefix, frame_);
  // A frame is its two files and its line in the .pvd, or nothing: a failed write takes
  // back the files of the frame already written.
  std::vector<std::string> written;
  try {
    if (compact)
      writeParticlePointsVtp(inDir(particlesFile), world.particles(), world.shapes().size(),
                             world.coordinationNumbers(), t);
    else
      writeParticlesVtp(inDir(particlesFile), world.particles(), world.shapes(),
                        world.coordinationNumbers(), t);
    written.push_back(inDir(particlesFile));
    writeContactsVtp(inDir(contactsFile), world.particles(), world.contacts(), t);
    written.push_back(inDir(contactsFile));
    if (wallsMove) {
      writeWallsVtp(inDir(wallsFile), world.scene(), world.particles(), t);
      written.push_back(inDir(wallsFile));
    }
    particleFrames_.emplace_back(t, particlesFile);
    contactFrames_.emplace_back(t, contactsFile);
    wallFrames_.push_back(wallsFile);
    writePvd();
  } catch (...) {
    if (particleFrames_.size() > static_cast<std::size_t>(frame_)) {
      particleFrames_.pop_back();
      contactFrames_.pop_back();
      wallFrames_.pop_back();
    }
    std::error_code ec;
    for (const std::string& f : written) std::filesystem::remove(f, ec);
    throw;
  }
  ++frame_;
}

void VtkSeriesWriter::writeWalls(const World& world) {
  // The walls do not move: one file serves every frame.
  writeWallsVtp((std::filesystem::path(directory_) / kWallsFile).string(), world.scene(),
                world.particles());
  wallsWritten_ = true;
}

void VtkSeriesWriter::writePvd() {
  std::vector<PvdEntry> entries;
  entries.reserve(3 * particleFrames_.size());
  for (std::size_t k = 0; k < particleFrames_.size(); ++k) {
    const double t = particleFrames_[k].first;
    entries.push_back({t, kParticlesPart, particleFrames_[k].second});
    entries.push_back({t, kContactsPart, contactFrames_[k].second});
    entries.push_back({t, kWallsPart, wallFrames_[k]});
  }
  writeFileAtomic(pvdPath_, pvdText(entries));
}

}  // namespace cdem::io
