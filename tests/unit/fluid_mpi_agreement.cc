// 1 and N MPI ranks give the same answer: every rank also runs the scene
// alone (MPI_COMM_SELF) and compares its box of the distributed solution
// with the same cells of the serial one. The solver is accepted at
// agreement to 1e-12 (relative to max |u| and max |p|); that is the bound
// tested. The scenes cover periodic, wall (moving lid), open traction sides,
// open discs with backflow stabilisation, and the three convection schemes.
#include <cmath>
#include <iostream>

#include "../tests.h"
#include "fluid_helpers.h"

template <int dim>
void
compare(const std::string &name, const std::string &text)
{
  std::ostringstream             quiet;
  const auto                     prm = ifed_tests::fluid_parameters(text);
  ifed::fluid::NavierStokes<dim> distributed(prm, MPI_COMM_WORLD, quiet),
    serial(prm, MPI_COMM_SELF, quiet);
  distributed.setup();
  serial.setup();
  distributed.run(false);
  serial.run(false);
  const auto &L = distributed.layout(), &S = serial.layout();
  double      diff[2] = {0, 0}, size[2] = {0, 0};
  for (int c = -1; c < dim; ++c)
    {
      ifed::fluid::Index3 b, e;
      L.owned_range(c, b, e);
      const auto &a = c < 0 ? distributed.state().p : distributed.state().u[c];
      const auto &s = c < 0 ? serial.state().p : serial.state().u[c];
      for (int k = b[2]; k < e[2]; ++k)
        for (int j = b[1]; j < e[1]; ++j)
          for (int i = b[0]; i < e[0]; ++i)
            {
              const double v      = s[S.index(i, j, k)];
              diff[c < 0 ? 1 : 0] = std::max(diff[c < 0 ? 1 : 0],
                                             std::abs(a[L.index(i, j, k)] - v));
              size[c < 0 ? 1 : 0] = std::max(size[c < 0 ? 1 : 0], std::abs(v));
            }
    }
  MPI_Allreduce(MPI_IN_PLACE, diff, 2, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  MPI_Allreduce(MPI_IN_PLACE, size, 2, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  const double du = diff[0] / std::max(size[0], 1e-300),
               dp = diff[1] / std::max(size[1], 1e-300);
  const int ranks = dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD);
  if (dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0)
    {
      dealii::deallog << name << ": " << ranks << " ranks vs 1 agree to 1e-12: "
                      << ifed_tests::yes(du <= 1e-12 && dp <= 1e-12)
                      << std::endl;
      std::cout << name << " du " << du << " dp " << dp << " steps "
                << distributed.time() << "\n";
    }
}

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  if (dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0)
    ifed_tests::initlog();
  const std::string few = "subsection Time\nset Maximum steps = 6\nend\n";
  compare<2>("Taylor-Green 2D centred", ifed_tests::taylor_green_2d(32) + few);
  compare<2>("Taylor-Green 2D upwind",
             ifed_tests::taylor_green_2d(32, "upwind") + few);
  compare<2>("Taylor-Green 2D nu = 1e-4 (Helmholtz by smoothing)",
             ifed_tests::taylor_green_2d(32, "cui", 1e-4) + few);
  compare<2>(
    "cavity cui",
    "set Cells = 32, 32\nset Convection = cui\nset Initial velocity = 0; 0\n"
    "subsection Time\nset Time step = 0.01\nset Maximum steps = 10\nend\n"
    "subsection Boundary\nset y+ velocity = 1; 0\nend\n");
  compare<2>(
    "Poiseuille traction",
    "set Domain upper = 2, 1\nset Cells = 32, 16\nset Viscosity = 1\nset "
    "Initial velocity = 0; 0\n"
    "subsection Time\nset Time step = 0.01\nset Maximum steps = 10\nend\n"
    "subsection Boundary\nset x- = open\nset x- pressure = 1\nset x+ = "
    "open\nend\n");
  compare<3>(
    "pulsatile box, open discs with backflow",
    "set Dimension = 3\nset Domain upper = 1, 1, 2\nset Cells = 16, 16, "
    "32\nset Convection = cui\n"
    "set Initial velocity = 0; 0; 0\n"
    "subsection Time\nset Time step = 0.02\nset Maximum steps = 5\nend\n"
    "subsection Boundary\n"
    "set z- velocity = 0; 0; if((x-0.5)^2+(y-0.5)^2 < 0.04, "
    "2*(1-((x-0.5)^2+(y-0.5)^2)/0.04)*sin(pi*(t+0.3))^2, 0)\n"
    "set Open regions = left: z+: disc 0.3, 0.5, 2, 0.15: backflow; right: z+: "
    "disc 0.7, 0.5, 2, 0.15\n"
    "end\n");
  compare<3>("Beltrami 3D", ifed_tests::beltrami_3d(16) + few);
}
