// The structure's one VTU writer (PartOutput, used by the quasi-static and
// the coupled runs): under a homogeneous deformation F of a box (2D plane
// strain, 3D; P1, P2) every cell's mean J is det F and its mean Cauchy stress
// is P F^T / J of the law itself (Material::stress at F, with fibres and an
// active fibre strain), both exact for a homogeneous field up to round-off
// (1e-10 relative to |sigma|: sums of a few dozen terms of size |P|); the
// files: the PVTU lists one piece per rank, each piece holds its rank's
// cells and names the fields (displacement, the caller's velocity, J,
// stress, material, rank, fibres), the PVD lists every call with its time;
// the points of the deformed output (zlib-compressed Float32, decoded here)
// are F X of the unit box and span it (F^-1 x within 1e-6 of [0, 1]^dim:
// float32 round-off), those of the reference output the box itself.
#include "../tests.h"
#include "structure_helpers.h"

#include <deal.II/base/function.h>

#include <deal.II/grid/grid_generator.h>

#include <deal.II/numerics/vector_tools.h>

#include <ifed/structure/part.h>
#include <ifed/structure/part_output.h>

#include <cstring>
#include <sys/stat.h>
#include <zlib.h>

using namespace dealii;
using namespace ifed::structure;
using ifed_tests::count_of;
using ifed_tests::Homogeneous;
using ifed_tests::read_file;

namespace
{
  /** Base64 (RFC 4648) to bytes, up to the first padding character. */
  std::vector<unsigned char>
  base64(const std::string &text)
  {
    const std::string          table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::vector<unsigned char> out;
    unsigned int               bits = 0, n = 0;
    for (const char c : text)
      {
        const auto v = table.find(c);
        if (v == std::string::npos)
          break;
        bits = ((bits << 6) | v) & 0xffffff;
        n += 6;
        if (n >= 8)
          {
            n -= 8;
            out.push_back((bits >> n) & 0xff);
          }
      }
    return out;
  }

  /**
   * The points of a VTU piece written by deal.II (one zlib block of
   * Float32: a header of four 32-bit counts, then the compressed data, each
   * base64-encoded), 3 coordinates each; empty if the layout differs.
   */
  std::vector<float>
  vtu_points(const std::string &vtu)
  {
    const auto array = vtu.find("<DataArray", vtu.find("<Points>"));
    if (array == std::string::npos)
      return {};
    const auto  begin = vtu.find('>', array) + 1, end = vtu.find("</DataArray>", begin);
    std::string text;
    for (const char c : vtu.substr(begin, end - begin))
      if (!std::isspace(static_cast<unsigned char>(c)))
        text += c;
    const std::vector<unsigned char> header = base64(text.substr(0, 24));
    if (header.size() != 16 || text.size() < 24)
      return {};
    std::uint32_t counts[4];
    std::memcpy(counts, header.data(), 16);
    if (counts[0] != 1)
      return {};
    const std::vector<unsigned char> data = base64(text.substr(24));
    std::vector<float>               points(counts[1] / sizeof(float));
    uLongf                           size = counts[1];
    if (data.size() < counts[3] ||
        uncompress(reinterpret_cast<Bytef *>(points.data()), &size, data.data(), counts[3]) != Z_OK ||
        size != counts[1])
      return {};
    return points;
  }

  /** Whether F^-1 x of every point lies in [0, 1]^dim within 1e-6 and the points reach 0 and 1 along each axis. */
  template <int dim>
  bool
  spans_image_of_unit_box(const std::vector<float> &points, const Tensor<2, dim> &F)
  {
    if (points.empty())
      return false;
    const Tensor<2, dim> F_inverse = invert(F);
    double               lo[dim], hi[dim];
    for (unsigned int d = 0; d < dim; ++d)
      lo[d] = 1, hi[d] = 0;
    for (std::size_t p = 0; p + 2 < points.size(); p += 3)
      {
        Tensor<1, dim> x;
        for (unsigned int d = 0; d < dim; ++d)
          x[d] = points[p + d];
        const Tensor<1, dim> X = F_inverse * x;
        for (unsigned int d = 0; d < dim; ++d)
          {
            if (X[d] < -1e-6 || X[d] > 1 + 1e-6)
              return false;
            lo[d] = std::min(lo[d], X[d]);
            hi[d] = std::max(hi[d], X[d]);
          }
      }
    bool spans = true;
    for (unsigned int d = 0; d < dim; ++d)
      spans = spans && lo[d] < 1e-6 && hi[d] > 1 - 1e-6;
    return spans;
  }

  template <int dim>
  void
  check(const unsigned int degree)
  {
    StructureParameters p;
    p.degree            = degree;
    p.quadrature_points = degree + 1;
    MaterialParameters m;
    Material::apply_preset("ventricles", m); // Holzapfel-Ogden
    m.beta              = 5.0e4;
    m.activation        = "none";
    m.prestrain_gamma_f = -0.05;
    p.materials[0]      = m;
    p.fibre_rule        = "constant";
    p.fibre_direction   = Tensor<1, 3>({std::cos(0.3), std::sin(0.3), 0.0});
    p.sheet_direction   = Tensor<1, 3>({-std::sin(0.3), std::cos(0.3), 0.0});
    p.active_strain_time = -1;
    Triangulation<dim> quads, simplices;
    GridGenerator::subdivided_hyper_cube(quads, 3, 0.0, 1.0);
    GridGenerator::convert_hypercube_to_simplex_mesh(quads, simplices);
    Part<dim> part(p, MPI_COMM_WORLD);
    part.setup(simplices);

    Tensor<2, dim> F;
    for (unsigned int a = 0; a < dim; ++a)
      for (unsigned int b = 0; b < dim; ++b)
        F[a][b] = (a == b ? 1.0 + 0.1 * (a + 1) : 0.0) + (a < b ? 0.05 * (a + b) : 0.0);
    TrilinosWrappers::MPI::Vector owned(part.owned, part.comm), u(part.owned, part.relevant, part.comm),
      v(part.owned, part.relevant, part.comm);
    VectorTools::interpolate(*part.mapping, part.dof_handler, Homogeneous<dim>(F), owned);
    u = owned;
    owned *= 2.0;
    v = owned; // a nodal field other than u

    // the reference: the law at F (plane strain: F_33 = 1)
    Tensor<2, 3> F3 = unit_symmetric_tensor<3>();
    for (unsigned int a = 0; a < dim; ++a)
      for (unsigned int b = 0; b < dim; ++b)
        F3[a][b] = F[a][b];
    const double       J     = determinant(F3);
    const double       Ta    = 3.0e3;
    const Tensor<2, 3> sigma = part.material(0).stress(F3, part.fibre_frames(part.local.cells[0])[0],
                                                       part.active_fibre_strain(0), Ta) *
                               transpose(F3) / J;
    PartOutput<dim>    output(part, dim == 2 ? "out-2d" : "out-3d");
    const auto         cells     = output.cell_fields(u, 1.0, Ta);
    const unsigned int index_i[6] = {0, 1, 2, 0, 0, 1}, index_j[6] = {0, 1, 2, 1, 2, 2};
    double             J_error = 0, stress_error = 0;
    for (const auto &cell : part.local.cells)
      {
        const unsigned int k = cell->active_cell_index();
        J_error              = std::max(J_error, std::abs(cells.J[k] - J));
        for (unsigned int s = 0; s < 6; ++s)
          stress_error = std::max(stress_error, std::abs(cells.stress[s][k] - sigma[index_i[s]][index_j[s]]));
      }
    J_error      = Utilities::MPI::max(J_error, part.comm);
    stress_error = Utilities::MPI::max(stress_error, part.comm) / sigma.norm();

    // the files, twice
    const std::string dir = dim == 2 ? "out-2d" : "out-3d";
    if (Utilities::MPI::this_mpi_process(part.comm) == 0)
      mkdir(dir.c_str(), 0755);
    MPI_Barrier(part.comm);
    output.write(u, 0.25, 0, false, 1.0, Ta, {{"velocity", &v}});
    output.write(u, 0.5, 1, true, 1.0, Ta, {{"velocity", &v}});
    MPI_Barrier(part.comm);
    const unsigned int ranks = Utilities::MPI::n_mpi_processes(part.comm);
    bool               files = output.records.size() == 2 && output.records[1].first == 0.5;
    if (Utilities::MPI::this_mpi_process(part.comm) == 0 && files)
      {
        files = count_of(read_file(dir + "/structure.pvd"), "<DataSet ") == 2;
        // record 0 on the reference mesh (X), record 1 on the deformed one (F X)
        for (unsigned int r = 0; r < 2; ++r)
          {
            const std::string pvtu    = read_file(dir + "/" + output.records[r].second);
            unsigned int      n_cells = 0;
            std::vector<float> points; // of all pieces
            files                     = files && count_of(pvtu, "<Piece ") == ranks;
            for (std::size_t at = pvtu.find("Source=\""); at != std::string::npos; at = pvtu.find("Source=\"", at + 1))
              {
                const std::string piece = read_file(dir + "/" + pvtu.substr(at + 8, pvtu.find('"', at + 8) - at - 8));
                for (const std::string name : {"displacement", "velocity", "\"J\"", "stress_xx", "stress_xy",
                                               "material_id", "rank", "fibre_x"})
                  files = files && piece.find(name) != std::string::npos;
                const std::vector<float> p = vtu_points(piece);
                files                      = files && !p.empty();
                points.insert(points.end(), p.begin(), p.end());
                const auto cells_at = piece.find("NumberOfCells=\"");
                if (cells_at != std::string::npos)
                  n_cells += std::stoi(piece.substr(cells_at + 15));
              }
            // deal.II's patches: at least one VTU cell per mesh cell (P2: the patch's subdivision)
            files = files && n_cells >= part.tria.n_global_active_cells() &&
                    spans_image_of_unit_box<dim>(points, r == 0 ? unit_symmetric_tensor<dim>() : F);
          }
      }
    files = Utilities::MPI::min(int(files), part.comm) > 0;
    deallog << dim << "D P" << degree << ": |J - det F| < 1e-12: " << (J_error < 1e-12 ? "yes" : "NO")
            << ", |sigma - P F^T / J| < 1e-10 |sigma|: " << (stress_error < 1e-10 ? "yes" : "NO")
            << ", PVTU pieces, fields and PVD records: " << (files ? "yes" : "NO") << std::endl;
  }
} // namespace

int
main(int argc, char **argv)
{
  Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  if (Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0)
    ifed_tests::initlog();
  for (const unsigned int degree : {1u, 2u})
    {
      check<2>(degree);
      check<3>(degree);
    }
}
