// Spreading and interpolation on the MAC grid (coupling::MacTransfer), 2D
// and 3D, every kernel, a periodic box and a walled box, on 1 and 2 ranks
// (each rank holds its own share of the points, not the points of its box,
// so the routing is exercised). Checked against exact identities:
//  - adjoint: sum_x f . u h^dim = sum_q V_q . U_q for arbitrary u and V;
//  - force: sum_x f h^dim = sum_q V_q (periodic box: also across the seam);
//  - torque: sum_x x x f h^dim = sum_q X_q x V_q (walled box; it needs the
//    first-moment condition, which every kernel meets);
//  - constant and linear fields are interpolated exactly;
//  - a quadratic field, u = (x + 2 y^2, 2 x + 3 x^2 - 2 y) (IBAMR's
//    interpolate_velocity_01 test): the error is exactly a h^2 m2 with m2
//    the kernel's second moment (2 h^2 m2 in u, 3 h^2 m2 in v): equality for
//    the B-splines (constant m2: 1/4, 1/3), a bound with the largest m2 for
//    the others;
//  - a point nearer a wall than the kernel allows is reported.
// Tolerances: 1e-12 relative for the identities (sums of ~1e5 terms in
// double); the quadratic error against its prediction 1e-9 relative to
// h^2 (round-off of the field values ~1e-16 / h^2).
#include <ifed/base/exceptions.h>
#include <ifed/coupling/mac_transfer.h>
#include <ifed/fluid/grid.h>

#include <cmath>

#include "../tests.h"

using namespace ifed;
using coupling::Kernel;
using coupling::MacGrid;
using coupling::MacTransfer;
using dealii::Point;
using dealii::Tensor;

namespace
{
  template <int dim>
  std::array<double, 3>
  face_position(const MacGrid &g,
                const int      c,
                const int      i,
                const int      j,
                const int      k)
  {
    const int             idx[3] = {i, j, k};
    std::array<double, 3> x{{0, 0, 0}};
    for (int d = 0; d < dim; ++d)
      x[d] = g.lower[d] + (idx[d] + (d == c ? 0.0 : 0.5)) * g.h;
    return x;
  }

  /** Sum over the owned faces of component c of F(x, value). */
  template <int dim, class F>
  double
  owned_sum(const MacGrid &g, const int c, F &&f)
  {
    fluid::Index3 b, e;
    g.layout.owned_range(c, b, e);
    double s = 0;
    for (int k = b[2]; k < e[2]; ++k)
      for (int j = b[1]; j < e[1]; ++j)
        for (int i = b[0]; i < e[0]; ++i)
          s += f(face_position<dim>(g, c, i, j, k), g.layout.index(i, j, k));
    return dealii::Utilities::MPI::sum(s, g.layout.comm);
  }

  template <int dim, class F>
  void
  fill(const MacGrid &g, std::array<std::vector<double>, 3> &u, F &&f)
  {
    for (int c = 0; c < dim; ++c)
      {
        u[c].assign(g.layout.size, 0.0);
        owned_sum<dim>(
          g, c, [&](const std::array<double, 3> &x, const std::size_t m) {
            u[c][m] = f(c, x);
            return 0.0;
          });
      }
  }

  void
  report(const std::string &what, const double error, const double tolerance)
  {
    if (dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0)
      {
        dealii::deallog << what << ": " << ifed_tests::yes(error <= tolerance)
                        << std::endl;
        if (!(error <= tolerance))
          std::cout << what << ": " << error << " > " << tolerance << "\n";
      }
  }

  /**
   * Coupling/Wall contact on the lower sides: points on a wall, a quarter
   * cell beyond it and just inside interpolate a linear field exactly when
   * the arrays hold it in their ghost layers beyond the walls too (as the
   * fluid's reflection does for a field that is odd about the wall); a point
   * further beyond is reported, and too few ghost layers are refused.
   */
  template <int dim>
  void
  check_wall_contact(const Kernel &kernel, const std::string &label)
  {
    const MPI_Comm comm = MPI_COMM_WORLD;
    const int      N    = dim == 2 ? 64 : 24;
    MacGrid        g;
    g.layout = fluid::decompose(comm,
                                dim,
                                {{N, N, dim == 3 ? N : 1}},
                                {{false, false, false}},
                                kernel.reach());
    g.lower  = {{0, 0, 0}};
    g.h      = 1.0 / N;
    for (unsigned int d = 0; d < dim; ++d)
      g.contact[2 * d] = true;
    MacTransfer<dim> transfer(g, kernel);
    const auto       linear = [](const int c, const Point<dim> &x) {
      return 0.3 * c + (1.5 + c) * x[0] - 0.5 * x[1] +
             (dim == 3 ? 0.25 * x[dim - 1] : 0.0);
    };
    // the field at every stored entry, ghosts beyond the walls included
    std::array<std::vector<double>, 3> u;
    const fluid::Layout               &L = g.layout;
    for (int c = 0; c < dim; ++c)
      {
        u[c].assign(L.size, 0.0);
        for (int k = L.lo[2]; k < L.lo[2] + L.ext[2]; ++k)
          for (int j = L.lo[1]; j < L.lo[1] + L.ext[1]; ++j)
            for (int i = L.lo[0]; i < L.lo[0] + L.ext[0]; ++i)
              {
                const auto x = face_position<dim>(g, c, i, j, k);
                Point<dim> p;
                for (int d = 0; d < dim; ++d)
                  p[d] = x[d];
                u[c][L.index(i, j, k)] = linear(c, p);
              }
      }
    // points on the lower walls, a quarter cell beyond and half a cell inside
    std::vector<Point<dim>> X;
    if (dealii::Utilities::MPI::this_mpi_process(comm) == 0)
      for (const double s : {-0.25, 0.0, 0.5})
        for (unsigned int d = 0; d < dim; ++d)
          {
            Point<dim> x;
            for (unsigned int e = 0; e < dim; ++e)
              x[e] = 0.37 + 0.1 * e;
            x[d] = s * g.h;
            X.push_back(x);
          }
    std::vector<Tensor<1, dim>> U;
    transfer.interpolate(u, X, U);
    double err = 0;
    for (std::size_t q = 0; q < X.size(); ++q)
      for (int c = 0; c < dim; ++c)
        err = std::max(err, std::abs(U[q][c] - linear(c, X[q])));
    report(label + ": wall contact: linear fields exact on and beyond a wall",
           dealii::Utilities::MPI::max(err, comm),
           1e-13);
    double distance = 0;
    report(label + ": wall contact: a quarter cell beyond is allowed",
           transfer.first_point_off_limits(X, distance) == -1 ? 0.0 : 1.0,
           0.0);
    if (!X.empty())
      X.back()[0] = -0.3 * g.h;
    const auto bad = transfer.first_point_off_limits(X, distance);
    report(label + ": wall contact: 0.3 cells beyond is reported",
           bad >= 0 && std::abs(distance + 0.3) < 1e-12 ? 0.0 : 1.0,
           0.0);
    // too few ghost layers for the fluid's values beyond the wall
    MacGrid thin = g;
    thin.layout  = fluid::decompose(comm,
                                   dim,
                                   {{N, N, dim == 3 ? N : 1}},
                                   {{false, false, false}},
                                   kernel.reach() - 1);
    bool refused = false;
    try
      {
        MacTransfer<dim> t(thin, kernel);
      }
    catch (const ifed::InputError &)
      {
        refused = true;
      }
    report(label + ": wall contact: too few ghost layers refused",
           refused ? 0.0 : 1.0,
           0.0);
  }

  template <int dim>
  void
  check(const std::string &name, const bool periodic)
  {
    const MPI_Comm comm = MPI_COMM_WORLD;
    const int      rank = dealii::Utilities::MPI::this_mpi_process(comm);
    const int      N    = dim == 2 ? 64 : 24;
    MacGrid        g;
    g.layout = fluid::decompose(comm,
                                dim,
                                {{N, N, dim == 3 ? N : 1}},
                                {{periodic, periodic, periodic && dim == 3}},
                                2);
    g.lower  = {{0, 0, 0}};
    g.h      = 1.0 / N;
    const Kernel      kernel(name);
    MacTransfer<dim>  transfer(g, kernel);
    const std::string label =
      std::to_string(dim) + "D " + name + (periodic ? " periodic" : " walls");

    // this rank's points: a rank-dependent share of a deterministic set,
    // inside [0.2, 0.8]^dim (periodic: also across the seam)
    std::vector<Point<dim>>     X;
    std::vector<Tensor<1, dim>> V;
    const unsigned int          n_points = dim == 2 ? 300 : 200;
    for (unsigned int q = 0; q < n_points; ++q)
      if (int(q % dealii::Utilities::MPI::n_mpi_processes(comm)) == rank)
        {
          Point<dim>     x;
          Tensor<1, dim> v;
          for (int d = 0; d < dim; ++d)
            {
              x[d] =
                0.2 +
                0.6 * std::fmod(0.618034 * (q + 1) * (d + 1.3) + 0.1 * d, 1.0);
              if (periodic && q % 3 == 0)
                x[d] += 0.55; // beyond the upper side: wrapped
              v[d] = std::sin(1.7 * q + d);
            }
          X.push_back(x);
          V.push_back(v);
        }
    std::array<std::vector<double>, 3> f, u;
    for (int c = 0; c < dim; ++c)
      f[c].assign(g.layout.size, 0.0);
    transfer.spread(X, V, f);
    fill<dim>(g, u, [](const int c, const std::array<double, 3> &x) {
      return std::cos(3.1 * x[0] + 1.3 * c) * std::sin(2.3 * x[1] + 0.4) +
             0.3 * x[2];
    });
    std::vector<Tensor<1, dim>> U;
    transfer.interpolate(u, X, U);
    const double hd        = std::pow(g.h, dim);
    double       grid_side = 0, point_side = 0, scale = 0;
    for (int c = 0; c < dim; ++c)
      grid_side +=
        owned_sum<dim>(g,
                       c,
                       [&](const std::array<double, 3> &, const std::size_t m) {
                         return f[c][m] * u[c][m] * hd;
                       });
    for (std::size_t q = 0; q < X.size(); ++q)
      {
        point_side += V[q] * U[q];
        scale += V[q].norm() * U[q].norm();
      }
    point_side = dealii::Utilities::MPI::sum(point_side, comm);
    scale      = dealii::Utilities::MPI::sum(scale, comm);
    report(label + ": S and J adjoint",
           std::abs(grid_side - point_side) / scale,
           1e-12);

    // total force (and torque about the origin in the walled box)
    Tensor<1, dim> total;
    double         torque_points = 0, torque_grid = 0, vscale = 0;
    for (std::size_t q = 0; q < X.size(); ++q)
      {
        total += V[q];
        torque_points += X[q][0] * V[q][1] - X[q][1] * V[q][0];
        vscale += V[q].norm();
      }
    vscale           = dealii::Utilities::MPI::sum(vscale, comm);
    torque_points    = dealii::Utilities::MPI::sum(torque_points, comm);
    double force_err = 0;
    for (int c = 0; c < dim; ++c)
      {
        const double grid_total =
          owned_sum<dim>(g,
                         c,
                         [&](const std::array<double, 3> &,
                             const std::size_t m) { return f[c][m] * hd; });
        force_err =
          std::max(force_err,
                   std::abs(grid_total -
                            dealii::Utilities::MPI::sum(total[c], comm)));
      }
    report(label + ": total force conserved", force_err / vscale, 1e-12);
    if (!periodic)
      {
        torque_grid = owned_sum<dim>(g,
                                     1,
                                     [&](const std::array<double, 3> &x,
                                         const std::size_t            m) {
                                       return x[0] * f[1][m] * hd;
                                     }) -
                      owned_sum<dim>(g,
                                     0,
                                     [&](const std::array<double, 3> &x,
                                         const std::size_t            m) {
                                       return x[1] * f[0][m] * hd;
                                     });
        report(label + ": torque conserved",
               std::abs(torque_grid - torque_points) / vscale,
               1e-12);
      }

    // linear fields exactly (periodic: a constant)
    fill<dim>(g, u, [&](const int c, const std::array<double, 3> &x) {
      return periodic
               ? 0.7 - 0.2 * c
               : 0.7 - 0.2 * c + (1.5 + c) * x[0] - 0.5 * x[1] + 0.25 * x[2];
    });
    transfer.interpolate(u, X, U);
    double lin_err = 0;
    for (std::size_t q = 0; q < X.size(); ++q)
      for (int c = 0; c < dim; ++c)
        {
          const double z     = dim == 3 ? X[q][dim - 1] : 0.0;
          const double exact = periodic ? 0.7 - 0.2 * c
                                        : 0.7 - 0.2 * c + (1.5 + c) * X[q][0] -
                                            0.5 * X[q][1] + 0.25 * z;
          lin_err            = std::max(lin_err, std::abs(U[q][c] - exact));
        }
    lin_err = dealii::Utilities::MPI::max(lin_err, comm);
    report(label + (periodic ? ": constants exact" : ": linear fields exact"),
           lin_err,
           1e-13);

    if (!periodic)
      {
        // the quadratic field and its predicted error a h^2 m2
        fill<dim>(g, u, [](const int c, const std::array<double, 3> &x) {
          return c == 0   ? x[0] + 2 * x[1] * x[1]
                 : c == 1 ? 2 * x[0] + 3 * x[0] * x[0] - 2 * x[1]
                          : 0.0;
        });
        transfer.interpolate(u, X, U);
        double m2_max = 0;
        for (unsigned int n = 0; n <= 100; ++n)
          {
            double       w[Kernel::max_support];
            const double x     = 5 + n / 100.0;
            const int    first = kernel.weights(x, w);
            double       m2    = 0;
            for (unsigned int k = 0; k < kernel.support(); ++k)
              m2 += (x - first - int(k)) * (x - first - int(k)) * w[k];
            m2_max = std::max(m2_max, m2);
          }
        const bool constant_m2 = name == "BSPLINE_3" || name == "BSPLINE_4";
        double     worst = 0, err_u = 0, err_v = 0;
        for (std::size_t q = 0; q < X.size(); ++q)
          {
            const double x = X[q][0], y = X[q][1];
            const double eu = U[q][0] - (x + 2 * y * y),
                         ev = U[q][1] - (2 * x + 3 * x * x - 2 * y);
            err_u           = std::max(err_u, std::abs(eu));
            err_v           = std::max(err_v, std::abs(ev));
            if (constant_m2)
              worst = std::max(worst,
                               std::max(std::abs(eu - 2 * g.h * g.h * m2_max),
                                        std::abs(ev - 3 * g.h * g.h * m2_max)));
          }
        err_u = dealii::Utilities::MPI::max(err_u, comm);
        err_v = dealii::Utilities::MPI::max(err_v, comm);
        worst = dealii::Utilities::MPI::max(worst, comm);
        if (constant_m2)
          report(label + ": quadratic field error = a h^2 m2",
                 worst / (g.h * g.h),
                 1e-9);
        else
          report(label + ": quadratic field error <= a h^2 max m2",
                 std::max(err_u / (2 * m2_max), err_v / (3 * m2_max)) /
                   (g.h * g.h),
                 1 + 1e-9);
        if (rank == 0)
          std::cout << label << " quadratic field: max error u " << err_u
                    << ", v " << err_v << " (h = 1/" << N << ")\n";

        // a point too near a wall is reported
        std::vector<Point<dim>> near(X);
        if (rank == 0 && !near.empty())
          near.back()[0] = 0.5 * g.h;
        double     distance = 0;
        const auto bad      = transfer.first_point_off_limits(near, distance);
        report(label + ": a point half a cell from a wall is reported",
               rank == 0 ? (bad == (long long)(near.size() - 1) &&
                                std::abs(distance - 0.5) < 1e-12
                              ? 0.0
                              : 1.0)
                         : 0.0,
               0.0);
        report(label + ": the points inside are not",
               transfer.first_point_off_limits(X, distance) == -1 ? 0.0 : 1.0,
               0.0);
        check_wall_contact<dim>(kernel, label);
      }
  }
} // namespace

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  if (dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0)
    ifed_tests::initlog();
  for (const auto &name : Kernel::names())
    for (const bool periodic : {true, false})
      {
        check<2>(name, periodic);
        check<3>(name, periodic);
      }
}
