// readVtp: VTK's XML reader, its output copied into plain containers.
#include "cdem/io/vtk_read.h"

#include <fmt/format.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkIdList.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkXMLPolyDataReader.h>

#include "cdem/io/vtk_error_capture.h"

namespace cdem::io {
namespace {

std::map<std::string, VtpArray> copyArrays(vtkFieldData* fields) {
  std::map<std::string, VtpArray> out;
  if (!fields) return out;
  for (int k = 0; k < fields->GetNumberOfArrays(); ++k) {
    vtkDataArray* a = fields->GetArray(k);
    if (!a || !a->GetName()) continue;  // strings and unnamed arrays are not ours
    VtpArray copy;
    copy.components = a->GetNumberOfComponents();
    const vtkIdType n = a->GetNumberOfTuples();
    copy.values.reserve(static_cast<std::size_t>(n * copy.components));
    for (vtkIdType t = 0; t < n; ++t)
      for (int c = 0; c < copy.components; ++c) copy.values.push_back(a->GetComponent(t, c));
    out[a->GetName()] = std::move(copy);
  }
  return out;
}

}  // namespace

VtpContents readVtp(const std::string& path) {
  vtkNew<vtkXMLPolyDataReader> reader;
  detail::VtkErrorCapture errors;
  errors.watch(reader);
  reader->SetReaderErrorObserver(errors.command());
  reader->SetParserErrorObserver(errors.command());
  if (!reader->CanReadFile(path.c_str()))
    throw Error(fmt::format("'{}' is not a readable .vtp file", path));
  reader->SetFileName(path.c_str());
  reader->Update();
  vtkPolyData* data = reader->GetOutput();
  if (errors.any() || !data)
    throw Error(fmt::format("cannot read '{}': {}", path,
                            errors.any() ? errors.messages() : "no output"));

  VtpContents out;
  if (vtkPoints* p = data->GetPoints()) {
    out.points.resize(static_cast<std::size_t>(p->GetNumberOfPoints()));
    for (vtkIdType i = 0; i < p->GetNumberOfPoints(); ++i) {
      double x[3];
      p->GetPoint(i, x);
      out.points[static_cast<std::size_t>(i)] = Vec3(x[0], x[1], x[2]);
    }
  }
  out.cells = data->GetNumberOfCells();
  vtkNew<vtkIdList> ids;
  for (vtkIdType c = 0; c < out.cells; ++c) {
    data->GetCellPoints(c, ids);
    out.cellSizes.push_back(static_cast<int>(ids->GetNumberOfIds()));
  }
  out.cellData = copyArrays(data->GetCellData());
  out.pointData = copyArrays(data->GetPointData());
  out.fieldData = copyArrays(data->GetFieldData());
  return out;
}

}  // namespace cdem::io
