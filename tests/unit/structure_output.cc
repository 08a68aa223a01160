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
// float32 round-off), those of the reference output the box itself; the
// displacement read back from every piece of both records is, at each
// written point x, the u of the part: (F - I) X with X = F^-1 x (deformed)
// or x (reference), within 1e-6 (float32 round-off).
#include <deal.II/base/function.h>

#include <deal.II/grid/grid_generator.h>
#include <deal.II/numerics/vector_tools.h>

#include <ifed/structure/part.h>
#include <ifed/structure/part_output.h>

#include <cstring>

#include "../tests.h"
#include "structure_helpers.h"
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
    const std::string table =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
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
   * The values of the DataArray of a VTU piece written by deal.II that
   * starts at @p array (one zlib block of Float32: a header of four 32-bit
   * counts, then the compressed data, each base64-encoded); empty if the
   * layout differs.
   */
  std::vector<float>
  vtu_data_array(const std::string &vtu, const std::size_t array)
  {
    if (array == std::string::npos)
      return {};
    const auto begin = vtu.find('>', array) + 1,
               end   = vtu.find("</DataArray>", begin);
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
        uncompress(reinterpret_cast<Bytef *>(points.data()),
                   &size,
                   data.data(),
                   counts[3]) != Z_OK ||
        size != counts[1])
      return {};
    return points;
  }

  /** The points of a VTU piece, 3 coordinates each; empty if the layout
   * differs. */
  std::vector<float>
  vtu_points(const std::string &vtu)
  {
    const auto points = vtu.find("<Points>");
    return points == std::string::npos
             ? std::vector<float>()
             : vtu_data_array(vtu, vtu.find("<DataArray", points));
  }

  /** The point-data array Name="@p name" of a VTU piece; empty if there is
   * none. */
  std::vector<float>
  vtu_point_data(const std::string &vtu, const std::string &name)
  {
    const auto point_data = vtu.find("<PointData");
    const auto at         = point_data == std::string::npos
                              ? point_data
                              : vtu.find("Name=\"" + name + "\"", point_data);
    return at == std::string::npos
             ? std::vector<float>()
             : vtu_data_array(vtu, vtu.rfind("<DataArray", at));
  }

  /**
   * The largest |d - (F - I) X| over the points of a piece, d the
   * displacement read back at the point x (3 components each, like the
   * points) and X = F_x^-1 x its reference position (F_x = I for the
   * reference output, F for the deformed one): the u of the part is the
   * interpolant of the homogeneous (F - I) X, exact at every point; 1 if the
   * arrays do not match.
   */
  template <int dim>
  double
  displacement_error(const std::vector<float> &points,
                     const std::vector<float> &d,
                     const Tensor<2, dim>     &F,
                     const Tensor<2, dim>     &F_x)
  {
    if (points.empty() || d.size() != points.size())
      return 1;
    const Tensor<2, dim> F_x_inverse = invert(F_x);
    double               error       = 0;
    for (std::size_t p = 0; p + 2 < points.size(); p += 3)
      {
        Tensor<1, dim> x;
        for (unsigned int c = 0; c < dim; ++c)
          x[c] = points[p + c];
        const Tensor<1, dim> X = F_x_inverse * x, expected = F * X - X;
        for (unsigned int c = 0; c < 3; ++c)
          error =
            std::max(error, std::abs(d[p + c] - (c < dim ? expected[c] : 0.0)));
      }
    return error;
  }

  /** Whether F^-1 x of every point lies in [0, 1]^dim within 1e-6 and the
   * points reach 0 and 1 along each axis. */
  template <int dim>
  bool
  spans_image_of_unit_box(const std::vector<float> &points,
                          const Tensor<2, dim>     &F)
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
    m.beta               = 5.0e4;
    m.activation         = "none";
    m.prestrain_gamma_f  = -0.05;
    p.materials[0]       = m;
    p.fibre_rule         = "constant";
    p.fibre_direction    = Tensor<1, 3>({std::cos(0.3), std::sin(0.3), 0.0});
    p.sheet_direction    = Tensor<1, 3>({-std::sin(0.3), std::cos(0.3), 0.0});
    p.active_strain_time = -1;
    Triangulation<dim> quads, simplices;
    GridGenerator::subdivided_hyper_cube(quads, 3, 0.0, 1.0);
    GridGenerator::convert_hypercube_to_simplex_mesh(quads, simplices);
    Part<dim> part(p, MPI_COMM_WORLD);
    part.setup(simplices);

    Tensor<2, dim> F;
    for (unsigned int a = 0; a < dim; ++a)
      for (unsigned int b = 0; b < dim; ++b)
        F[a][b] =
          (a == b ? 1.0 + 0.1 * (a + 1) : 0.0) + (a < b ? 0.05 * (a + b) : 0.0);
    TrilinosWrappers::MPI::Vector owned(part.owned, part.comm),
      u(part.owned, part.relevant, part.comm),
      v(part.owned, part.relevant, part.comm);
    VectorTools::interpolate(*part.mapping,
                             part.dof_handler,
                             Homogeneous<dim>(F),
                             owned);
    u = owned;
    owned *= 2.0;
    v = owned; // a nodal field other than u

    // the reference: the law at F (plane strain: F_33 = 1)
    Tensor<2, 3> F3 = unit_symmetric_tensor<3>();
    for (unsigned int a = 0; a < dim; ++a)
      for (unsigned int b = 0; b < dim; ++b)
        F3[a][b] = F[a][b];
    const double       J  = determinant(F3);
    const double       Ta = 3.0e3;
    const Tensor<2, 3> sigma =
      part.material(0).stress(F3,
                              part.fibre_frames(part.local.cells[0])[0],
                              part.active_fibre_strain(0),
                              Ta) *
      transpose(F3) / J;
    PartOutput<dim>    output(part, dim == 2 ? "out-2d" : "out-3d");
    const auto         cells      = output.cell_fields(u, 1.0, Ta);
    const unsigned int index_i[6] = {0, 1, 2, 0, 0, 1},
                       index_j[6] = {0, 1, 2, 1, 2, 2};
    double J_error = 0, stress_error = 0;
    for (const auto &cell : part.local.cells)
      {
        const unsigned int k = cell->active_cell_index();
        J_error              = std::max(J_error, std::abs(cells.J[k] - J));
        for (unsigned int s = 0; s < 6; ++s)
          stress_error = std::max(stress_error,
                                  std::abs(cells.stress[s][k] -
                                           sigma[index_i[s]][index_j[s]]));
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
    bool files = output.records.size() == 2 && output.records[1].first == 0.5;
    // of both records, all pieces: rank 0 reads them (1 until it has)
    double displacement_read_back =
      Utilities::MPI::this_mpi_process(part.comm) == 0 ? 1 : 0;
    if (Utilities::MPI::this_mpi_process(part.comm) == 0 && files)
      {
        files = count_of(read_file(dir + "/structure.pvd"), "<DataSet ") == 2;
        displacement_read_back = 0;
        // record 0 on the reference mesh (X), record 1 on the deformed one (F
        // X)
        for (unsigned int r = 0; r < 2; ++r)
          {
            const std::string pvtu =
              read_file(dir + "/" + output.records[r].second);
            unsigned int       n_cells = 0;
            std::vector<float> points; // of all pieces
            files = files && count_of(pvtu, "<Piece ") == ranks;
            for (std::size_t at = pvtu.find("Source=\"");
                 at != std::string::npos;
                 at = pvtu.find("Source=\"", at + 1))
              {
                const std::string piece = read_file(
                  dir + "/" +
                  pvtu.substr(at + 8, pvtu.find('"', at + 8) - at - 8));
                for (const std::string name : {"displacement",
                                               "velocity",
                                               "\"J\"",
                                               "stress_xx",
                                               "stress_xy",
                                               "material_id",
                                               "rank",
                                               "fibre_x"})
                  files = files && piece.find(name) != std::string::npos;
                const std::vector<float> p = vtu_points(piece);
                files                      = files && !p.empty();
                points.insert(points.end(), p.begin(), p.end());
                // the written displacement, read back at the written points
                displacement_read_back =
                  std::max(displacement_read_back,
                           displacement_error<dim>(
                             p,
                             vtu_point_data(piece, "displacement"),
                             F,
                             r == 0 ? unit_symmetric_tensor<dim>() : F));
                const auto cells_at = piece.find("NumberOfCells=\"");
                if (cells_at != std::string::npos)
                  n_cells += std::stoi(piece.substr(cells_at + 15));
              }
            // deal.II's patches: at least one VTU cell per mesh cell (P2: the
            // patch's subdivision)
            files = files && n_cells >= part.tria.n_global_active_cells() &&
                    spans_image_of_unit_box<dim>(
                      points, r == 0 ? unit_symmetric_tensor<dim>() : F);
          }
      }
    files = Utilities::MPI::min(int(files), part.comm) > 0;
    displacement_read_back =
      Utilities::MPI::max(displacement_read_back, part.comm);
    deallog << dim << "D P" << degree
            << ": |J - det F| < 1e-12: " << ifed_tests::yes(J_error < 1e-12)
            << ", |sigma - P F^T / J| < 1e-10 |sigma|: "
            << ifed_tests::yes(stress_error < 1e-10)
            << ", PVTU pieces, fields and PVD records: "
            << ifed_tests::yes(files)
            << ", VTU displacement = (F - I) X within 1e-6: "
            << ifed_tests::yes(displacement_read_back <= 1e-6) << std::endl;
    if (Utilities::MPI::this_mpi_process(part.comm) == 0)
      std::cout << dim << "D P" << degree << " VTU displacement error "
                << displacement_read_back << "\n";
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
