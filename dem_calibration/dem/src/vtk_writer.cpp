#include "suffusion/dem/vtk_writer.hpp"

#include <iomanip>

#include "suffusion/dem/measures.hpp"
#include "suffusion/tools/atomic_file.hpp"

namespace suffusion::dem {

void write_vtu(const Scene& scene, const std::string& path) {
  const Particles& p = scene.particles;
  const std::size_t n = p.size();
  const std::vector<double> moment = internal_moment_traces(scene);
  tools::AtomicFile file(path);
  {
    std::ostream& out = file.stream();
    out << std::setprecision(10);
    out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
        << "<UnstructuredGrid>\n<Piece NumberOfPoints=\"" << n << "\" NumberOfCells=\"" << n << "\">\n";
    out << "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i)
      out << p.position[i][0] << ' ' << p.position[i][1] << ' ' << p.position[i][2] << '\n';
    out << "</DataArray>\n</Points>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i) out << i << '\n';
    out << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i) out << i + 1 << '\n';
    out << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i) out << "1\n";
    out << "</DataArray>\n</Cells>\n<PointData Scalars=\"radius\">\n";
    out << "<DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i) out << p.radius[i] << '\n';
    out << "</DataArray>\n<DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i)
      out << p.velocity[i][0] << ' ' << p.velocity[i][1] << ' ' << p.velocity[i][2] << '\n';
    out << "</DataArray>\n<DataArray type=\"Float64\" Name=\"mp\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i) out << moment[i] << '\n';
    out << "</DataArray>\n<DataArray type=\"UInt32\" Name=\"id\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i) out << p.identifier[i] << '\n';
    out << "</DataArray>\n</PointData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  }
  file.commit();
}

}  // namespace suffusion::dem
