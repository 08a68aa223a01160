// Observed order of accuracy of the staggered-grid Navier-Stokes solver on
// exact solutions at fixed CFL (dt proportional to h): the 2D Taylor-Green
// vortex (N = 32, 64, 128; nu = 0.1, and nu = 1e-4 where the Helmholtz
// solves reduce to smoothing) and the 3D Beltrami flow (N = 16, 32). The solver
// is accepted at order >= 1.9 for velocity and >= 1.8 for pressure in L2 and
// L_inf; those are the bounds tested. Measured orders (about 2.0) are in
// doc/verification.md (contrib/benchmarks/fluid_study.py order).
#include <cmath>
#include <functional>
#include <iostream>

#include "../tests.h"
#include "fluid_helpers.h"

template <int dim>
std::array<double, 4>
errors_of(const std::string &text)
{
  std::ostringstream             quiet;
  ifed::fluid::NavierStokes<dim> solver(ifed_tests::fluid_parameters(text),
                                        MPI_COMM_WORLD,
                                        quiet);
  solver.setup();
  std::array<double, 4> e;
  solver.run(false);
  solver.errors(e[0], e[1], e[2], e[3]);
  return e;
}

template <int dim>
void
order_study(const std::vector<int>         &Ns,
            const std::string               name,
            std::function<std::string(int)> scene)
{
  std::vector<std::array<double, 4>> e;
  for (const int N : Ns)
    e.push_back(errors_of<dim>(scene(N)));
  const char *label[4] = {"velocity L2",
                          "velocity Linf",
                          "pressure L2",
                          "pressure Linf"};
  for (unsigned int q = 0; q < 4; ++q)
    {
      double worst = 1e300;
      for (unsigned int m = 1; m < Ns.size(); ++m)
        worst = std::min(worst,
                         std::log(e[m - 1][q] / e[m][q]) /
                           std::log(double(Ns[m]) / Ns[m - 1]));
      const double bound = q < 2 ? 1.9 : 1.8;
      dealii::deallog << name << " " << label[q] << ": order >= " << bound
                      << " " << ifed_tests::yes(worst >= bound) << std::endl;
      std::cout << name << " " << label[q] << " worst order " << worst << "\n";
    }
}

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  ifed_tests::initlog();
  order_study<2>({32, 64, 128}, "Taylor-Green 2D", [](int N) {
    return ifed_tests::taylor_green_2d(N);
  });
  // nu = 1e-4: rho h^2/(dt mu) is large, the Helmholtz solves are fine-level
  // Gauss-Seidel sweeps only (MultigridParameters::smoother_only_dominance)
  order_study<2>({32, 64, 128}, "Taylor-Green 2D nu = 1e-4", [](int N) {
    return ifed_tests::taylor_green_2d(N, "centred", 1e-4);
  });
  order_study<3>({16, 32}, "Beltrami 3D", [](int N) {
    return ifed_tests::beltrami_3d(N);
  });
}
