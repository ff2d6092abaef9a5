// Binary, zlib-compressed .vtp files of particles, contacts and walls, and the .pvd text.
#include "cdem/io/vtk_frames.h"

#include <fmt/format.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkFloatArray.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkXMLPolyDataWriter.h>

#include <algorithm>
#include <cmath>

#include "cdem/io/atomic_file.h"
#include "cdem/io/vtk_error_capture.h"

namespace cdem::io {
namespace {

vtkSmartPointer<vtkIntArray> intArray(const char* name, vtkIdType tuples) {
  auto a = vtkSmartPointer<vtkIntArray>::New();
  a->SetName(name);
  a->SetNumberOfComponents(1);
  a->SetNumberOfTuples(tuples);
  return a;
}

vtkSmartPointer<vtkDoubleArray> doubleArray(const char* name, int components, vtkIdType tuples) {
  auto a = vtkSmartPointer<vtkDoubleArray>::New();
  a->SetName(name);
  a->SetNumberOfComponents(components);
  a->SetNumberOfTuples(tuples);
  return a;
}

// A contact field as a cell array's tuple.
int components(double) { return 1; }
int components(const Vec3&) { return 3; }
void setTuple(vtkDoubleArray& a, vtkIdType k, double x) { a.SetValue(k, x); }
void setTuple(vtkDoubleArray& a, vtkIdType k, const Vec3& v) { a.SetTuple3(k, v.x(), v.y(), v.z()); }

/// Points are single precision: the files are for looking at, and halving their size
/// matters more than digits beyond the seventh.
vtkSmartPointer<vtkPoints> floatPoints(vtkIdType n) {
  auto p = vtkSmartPointer<vtkPoints>::New();
  p->SetDataTypeToFloat();
  p->SetNumberOfPoints(n);
  return p;
}

void setPoint(vtkPoints* p, vtkIdType i, const Vec3& x) { p->SetPoint(i, x.x(), x.y(), x.z()); }

/// ParaView shows a file's own time when it is opened alone rather than through the .pvd.
void addTime(vtkPolyData* data, double time) {
  auto t = doubleArray("TimeValue", 1, 1);
  t->SetValue(0, time);
  data->GetFieldData()->AddArray(t);
}

/// VTK composes the file in memory and cdem writes it: VTK's own file path aborted the
/// process when the disk filled (free(): invalid pointer, in its error path after the
/// failed write), and this way every frame gets the same all-or-nothing write as the other
/// files.
void writePolyDataAtomic(vtkPolyData* data, const std::string& path) {
  vtkNew<vtkXMLPolyDataWriter> writer;
  detail::VtkErrorCapture errors;
  errors.watch(writer);
  writer->WriteToOutputStringOn();
  writer->SetInputData(data);
  // Appended raw: the compressed blocks as bytes after the XML, not base64 text within it
  // (a third larger).
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();
  writer->SetCompressorTypeToZLib();
  // 64-bit block headers: a frame of a large run can exceed 4 GiB uncompressed.
  writer->SetHeaderTypeToUInt64();
  if (writer->Write() != 1)
    throw WriteError(path, fmt::format("cannot compose '{}': {}", path,
                                       errors.any() ? errors.messages() : "VTK writer failed"));
  writeFileAtomic(path, writer->GetOutputString());
}

/// Both particle writers' inputs: one value of each extra field a particle, and shape ids
/// that name a shape.
void checkParticleInput(const Particles& particles, std::size_t shapeCount,
                        const std::vector<ParticleField>& extra) {
  const std::size_t n = particles.size();
  for (const ParticleField& f : extra)
    if (f.values.size() != n)
      throw Error(fmt::format("field '{}' has {} values for {} particles", f.name, f.values.size(), n));
  for (std::size_t i = 0; i < n; ++i) {
    const ShapeId s = particles.shape[i];
    if (s < 0 || static_cast<std::size_t>(s) >= shapeCount)
      throw Error(fmt::format("particle {} has shape id {}, but there are {} shapes", i, s, shapeCount));
  }
}

/// Two unit vectors that complete `n` (unit) to a right-handed orthonormal basis.
std::pair<Vec3, Vec3> planeBasis(const Vec3& n) {
  const Vec3 helper = std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 u = n.cross(helper).normalized();
  return {u, n.cross(u)};
}

int materialIndex(const SceneDef& scene, const std::string& name) {
  for (std::size_t i = 0; i < scene.materials.size(); ++i)
    if (scene.materials[i].name == name) return static_cast<int>(i);
  return -1;
}

}  // namespace

void writeParticlesVtp(const std::string& path, const Particles& particles,
                       const std::vector<geometry::Shape>& shapes,
                       const std::vector<int>& coordination, double time,
                       const std::vector<ParticleField>& extra) {
  const std::size_t n = particles.size();
  checkParticleInput(particles, shapes.size(), extra);
  vtkIdType nPoints = 0, nCells = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const ShapeId s = particles.shape[i];
    nPoints += static_cast<vtkIdType>(shapes[s].surface.points.size());
    nCells += static_cast<vtkIdType>(shapes[s].surface.triangles.size());
  }

  auto points = floatPoints(nPoints);
  vtkNew<vtkCellArray> polys;
  polys->AllocateExact(nCells, 3 * nCells);
  auto id = intArray("id", nCells);
  auto shape = intArray("shape", nCells);
  auto velocity = doubleArray("velocity", 3, nCells);
  auto omega = doubleArray("angular_velocity", 3, nCells);
  auto coord = intArray("coordination", nCells);
  std::vector<vtkSmartPointer<vtkDoubleArray>> extraArrays;
  for (const ParticleField& f : extra) extraArrays.push_back(doubleArray(f.name.c_str(), 1, nCells));

  vtkIdType pointBase = 0, cell = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto pid = static_cast<ParticleId>(i);
    const geometry::TriangleMesh& mesh = shapes[particles.shape[i]].surface;
    const Mat3 rotation = particles.orientation[i].normalized().toRotationMatrix();
    const Vec3& x = particles.position[i];
    for (std::size_t k = 0; k < mesh.points.size(); ++k)
      setPoint(points, pointBase + static_cast<vtkIdType>(k), rotation * mesh.points[k] + x);

    const Vec3& v = particles.velocity[i];
    const Vec3 w = particles.omegaWorld(pid);
    const int c = i < coordination.size() ? coordination[i] : 0;
    for (const auto& tri : mesh.triangles) {
      const vtkIdType ids[3] = {pointBase + tri[0], pointBase + tri[1], pointBase + tri[2]};
      polys->InsertNextCell(3, ids);
      id->SetValue(cell, pid);
      shape->SetValue(cell, particles.shape[i]);
      velocity->SetTuple3(cell, v.x(), v.y(), v.z());
      omega->SetTuple3(cell, w.x(), w.y(), w.z());
      coord->SetValue(cell, c);
      for (std::size_t f = 0; f < extra.size(); ++f) extraArrays[f]->SetValue(cell, extra[f].values[i]);
      ++cell;
    }
    pointBase += static_cast<vtkIdType>(mesh.points.size());
  }

  vtkNew<vtkPolyData> data;
  data->SetPoints(points);
  data->SetPolys(polys);
  vtkCellData* cd = data->GetCellData();
  cd->AddArray(id);
  cd->AddArray(shape);
  cd->AddArray(velocity);
  cd->AddArray(omega);
  cd->AddArray(coord);
  for (const auto& a : extraArrays) cd->AddArray(a);
  addTime(data, time);
  writePolyDataAtomic(data, path);
}

void writeParticlePointsVtp(const std::string& path, const Particles& particles,
                            std::size_t shapeCount, const std::vector<int>& coordination,
                            double time, const std::vector<ParticleField>& extra) {
  const std::size_t n = particles.size();
  checkParticleInput(particles, shapeCount, extra);
  const auto count = static_cast<vtkIdType>(n);
  const auto floats = [&](const char* name, int components) {
    auto a = vtkSmartPointer<vtkFloatArray>::New();
    a->SetName(name);
    a->SetNumberOfComponents(components);
    a->SetNumberOfTuples(count);
    return a;
  };
  auto points = floatPoints(count);
  vtkNew<vtkCellArray> verts;
  verts->AllocateExact(count, count);
  auto id = intArray("id", count);
  auto shape = intArray("shape", count);
  auto orientation = floats("orientation", 4);
  auto radius = floats("bounding_radius", 1);
  auto velocity = floats("velocity", 3);
  auto omega = floats("angular_velocity", 3);
  auto coord = intArray("coordination", count);
  std::vector<vtkSmartPointer<vtkFloatArray>> extraArrays;
  for (const ParticleField& f : extra) extraArrays.push_back(floats(f.name.c_str(), 1));

  for (std::size_t i = 0; i < n; ++i) {
    const auto pid = static_cast<ParticleId>(i);
    const auto k = static_cast<vtkIdType>(i);
    const ShapeId s = particles.shape[i];
    setPoint(points, k, particles.position[i]);
    verts->InsertNextCell(1, &k);
    id->SetValue(k, pid);
    shape->SetValue(k, s);
    const Quat q = particles.orientation[i].normalized();
    orientation->SetTuple4(k, q.w(), q.x(), q.y(), q.z());
    radius->SetValue(k, static_cast<float>(particles.boundingRadius[i]));
    const Vec3& v = particles.velocity[i];
    velocity->SetTuple3(k, v.x(), v.y(), v.z());
    const Vec3 w = particles.omegaWorld(pid);
    omega->SetTuple3(k, w.x(), w.y(), w.z());
    coord->SetValue(k, i < coordination.size() ? coordination[i] : 0);
    for (std::size_t f = 0; f < extra.size(); ++f)
      extraArrays[f]->SetValue(k, static_cast<float>(extra[f].values[i]));
  }

  vtkNew<vtkPolyData> data;
  data->SetPoints(points);
  data->SetVerts(verts);
  vtkPointData* pd = data->GetPointData();
  pd->AddArray(id);
  pd->AddArray(shape);
  pd->AddArray(orientation);
  pd->AddArray(radius);
  pd->AddArray(velocity);
  pd->AddArray(omega);
  pd->AddArray(coord);
  for (const auto& a : extraArrays) pd->AddArray(a);
  addTime(data, time);
  writePolyDataAtomic(data, path);
}

void writeShapesVtp(const std::string& path, const std::vector<geometry::Shape>& shapes) {
  vtkIdType nPoints = 0, nCells = 0;
  for (const geometry::Shape& s : shapes) {
    nPoints += static_cast<vtkIdType>(s.surface.points.size());
    nCells += static_cast<vtkIdType>(s.surface.triangles.size());
  }
  // Double precision: written once, and the glyphs should carry no rounding of their own.
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(nPoints);
  vtkNew<vtkCellArray> polys;
  polys->AllocateExact(nCells, 3 * nCells);
  auto shape = intArray("shape", nCells);
  auto volume = doubleArray("volume", 1, nCells);
  vtkIdType pointBase = 0, cell = 0;
  for (std::size_t s = 0; s < shapes.size(); ++s) {
    const geometry::TriangleMesh& mesh = shapes[s].surface;
    for (std::size_t k = 0; k < mesh.points.size(); ++k)
      setPoint(points, pointBase + static_cast<vtkIdType>(k), mesh.points[k]);
    for (const auto& tri : mesh.triangles) {
      const vtkIdType ids[3] = {pointBase + tri[0], pointBase + tri[1], pointBase + tri[2]};
      polys->InsertNextCell(3, ids);
      shape->SetValue(cell, static_cast<int>(s));
      volume->SetValue(cell, shapes[s].volume);
      ++cell;
    }
    pointBase += static_cast<vtkIdType>(mesh.points.size());
  }
  vtkNew<vtkPolyData> data;
  data->SetPoints(points);
  data->SetPolys(polys);
  data->GetCellData()->AddArray(shape);
  data->GetCellData()->AddArray(volume);
  writePolyDataAtomic(data, path);
}

void writeContactsVtp(const std::string& path, const Particles& particles,
                      const std::vector<ContactRecord>& contacts, double time) {
  std::vector<const ContactRecord*> touching;
  for (const ContactRecord& c : contacts)
    if (c.touching) touching.push_back(&c);
  const auto nCells = static_cast<vtkIdType>(touching.size());

  auto points = floatPoints(2 * nCells);
  vtkNew<vtkCellArray> lines;
  lines->AllocateExact(nCells, 2 * nCells);
  // The fields the contact schema shows in frames (cdem/contact/contact.h), then the
  // normal force.
  std::vector<vtkSmartPointer<vtkDoubleArray>> fields;
  const ContactRecord blank;
  forEachContactField(blank, [&](const char* name, const auto& field, auto uses) {
    if constexpr ((decltype(uses)::value & kInFrames) != 0) fields.push_back(doubleArray(name, components(field), nCells));
  });
  auto normalForce = doubleArray("normal_force", 1, nCells);

  const auto count = static_cast<std::int64_t>(particles.size());
  for (vtkIdType k = 0; k < nCells; ++k) {
    const ContactRecord& c = *touching[static_cast<std::size_t>(k)];
    if (c.a < 0 || c.a >= count || (!isWall(c.b) && (c.b < 0 || c.b >= count)))
      throw Error(fmt::format("contact ({}, {}) names a particle that does not exist "
                              "({} particles)", c.a, c.b, count));
    // Lines between centres show the force network; a wall has no centre, so its
    // contacts end at the contact point.
    const Vec3 end = isWall(c.b) ? c.geometry.point : particles.position[c.b];
    setPoint(points, 2 * k, particles.position[c.a]);
    setPoint(points, 2 * k + 1, end);
    const vtkIdType ids[2] = {2 * k, 2 * k + 1};
    lines->InsertNextCell(2, ids);
    std::size_t f = 0;
    forEachContactField(c, [&](const char*, const auto& field, auto uses) {
      if constexpr ((decltype(uses)::value & kInFrames) != 0) setTuple(*fields[f++], k, field);
    });
    normalForce->SetValue(k, c.force.dot(c.geometry.normal));
  }

  vtkNew<vtkPolyData> data;
  data->SetPoints(points);
  data->SetLines(lines);
  for (const auto& a : fields) data->GetCellData()->AddArray(a);
  data->GetCellData()->AddArray(normalForce);
  addTime(data, time);
  writePolyDataAtomic(data, path);
}

void writeWallsVtp(const std::string& path, const SceneDef& scene, const Particles& particles, double time) {
  // Enough segments that the cylinder looks round at the particle scale of a typical scene.
  constexpr int kSegments = 96;
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToFloat();
  vtkNew<vtkCellArray> polys;
  auto material = vtkSmartPointer<vtkIntArray>::New();
  material->SetName("material");

  auto addPoint = [&](const Vec3& x) { return points->InsertNextPoint(x.x(), x.y(), x.z()); };
  auto addCell = [&](std::initializer_list<vtkIdType> ids, int mat) {
    polys->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.begin());
    material->InsertNextValue(mat);
  };

  if (scene.vessel.present) {
    const double r = scene.vessel.radius, h = scene.vessel.height;
    const int mat = materialIndex(scene, scene.vessel.material);
    std::vector<vtkIdType> bottom(kSegments), top(kSegments);
    for (int k = 0; k < kSegments; ++k) {
      const double phi = 2.0 * kPi * k / kSegments;
      const double cx = r * std::cos(phi), cy = r * std::sin(phi);
      bottom[static_cast<std::size_t>(k)] = addPoint(Vec3(cx, cy, 0.0));
      top[static_cast<std::size_t>(k)] = addPoint(Vec3(cx, cy, h));
    }
    // Side quads, wound so that their normals point into the vessel, where the
    // particles are (the wall's active side).
    for (std::size_t k = 0; k < bottom.size(); ++k) {
      const std::size_t next = (k + 1) % bottom.size();
      addCell({bottom[k], top[k], top[next], bottom[next]}, mat);
    }
    // Bottom disc as a fan, normal +z (up, into the vessel).
    const vtkIdType centre = addPoint(Vec3::Zero());
    for (std::size_t k = 0; k < bottom.size(); ++k)
      addCell({centre, bottom[k], bottom[(k + 1) % bottom.size()]}, mat);
  }

  for (const PlaneDef& plane : scene.planes) {
    const double len = plane.normal.norm();
    const Vec3 n = len > 0 ? Vec3(plane.normal / len) : Vec3::UnitZ();
    const Vec3& p = plane.point;
    auto inPlane = [&](const Vec3& x) {
      const Vec3 d = x - p;
      return (d - d.dot(n) * n).norm();
    };
    // Half the patch side: enough to cover, seen along the normal, everything that can
    // come near the plane in this scene.
    double half = 0.0;
    if (scene.vessel.present)
      half = std::max(half, inPlane(Vec3(0, 0, 0.5 * scene.vessel.height)) +
                                std::hypot(scene.vessel.radius, 0.5 * scene.vessel.height));
    for (const InsertionDef& ins : scene.insertions) {
      const double hz = 0.5 * (ins.regionZMax - ins.regionZMin);
      half = std::max(half, inPlane(Vec3(0, 0, 0.5 * (ins.regionZMin + ins.regionZMax))) +
                                std::hypot(ins.regionRadius, hz));
    }
    for (std::size_t i = 0; i < particles.size(); ++i) {
      const double rb = i < particles.boundingRadius.size() ? particles.boundingRadius[i] : 0.0;
      half = std::max(half, inPlane(particles.position[i]) + rb);
    }
    half = half > 0 ? 1.2 * half : 1.0;

    const auto [u, v] = planeBasis(n);
    const vtkIdType a = addPoint(p - half * u - half * v);
    const vtkIdType b = addPoint(p + half * u - half * v);
    const vtkIdType c = addPoint(p + half * u + half * v);
    const vtkIdType d = addPoint(p - half * u + half * v);
    addCell({a, b, c, d}, materialIndex(scene, plane.material));  // normal n: u x v = n
  }

  // The [[wall]]s of triangles as they are, each facing the particles (counter-clockwise).
  for (const WallDef& wall : scene.meshWalls) {
    const int mat = materialIndex(scene, wall.material);
    const vtkIdType first = points->GetNumberOfPoints();
    for (const Vec3& x : wall.vertices) addPoint(wall.motion.toWorld(time, x));
    for (const auto& t : wall.triangles) addCell({first + t[0], first + t[1], first + t[2]}, mat);
  }

  vtkNew<vtkPolyData> data;
  data->SetPoints(points);
  data->SetPolys(polys);
  data->GetCellData()->AddArray(material);
  writePolyDataAtomic(data, path);
}

namespace {

std::string xmlEscape(const std::string& in) {
  std::string out;
  for (char ch : in) {
    switch (ch) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += ch;
    }
  }
  return out;
}

}  // namespace

std::string pvdText(const std::vector<PvdEntry>& entries) {
  std::string s =
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      "  <Collection>\n";
  for (const PvdEntry& e : entries) {
    // Twelve digits: a frame's time is its step count times the step, and the last digits
    // of that product (0.05000000000000001) say nothing a reader needs.
    s += fmt::format("    <DataSet timestep=\"{:.12g}\" group=\"\" part=\"{}\" file=\"{}\"/>\n",
                     e.time, e.part, xmlEscape(e.file));
  }
  s += "  </Collection>\n</VTKFile>\n";
  return s;
}

}  // namespace cdem::io
