// The interface the coupling and the circulation models will use, checked
// against exact steady solutions of the Stokes/Navier-Stokes equations on a
// 2D channel [0, 2] x [0, 1] (mu = 1, walls at y = 0, 1):
//  1. set_region_pressure(): after changing the inlet pressure from 1 to 3
//     the steady flux is that of the Poiseuille parabola for G = 1.5
//     (exact on the MAC grid: 1/(12 mu) G + h^2 G / (24 mu), midpoint sum);
//  2. body_force(): a uniform force G = 0.5 on the u faces of a channel
//     periodic in x gives the parabola of G = 0.5;
//  3. divergence_source(): a source q = 0.1 in the channel between two open
//     ends adds exactly its integral (0.1 x 2 x 1) to the outflow.
// Tolerances: 1e-8 relative (the FGMRES tolerance is 1e-11 and the flows
// are steady to round-off at t = 4, the slowest viscous mode decaying as
// exp(-pi^2 t)).
#include <cmath>
#include <iostream>

#include "../tests.h"
#include "fluid_helpers.h"

const std::string channel =
  "set Domain upper = 2, 1\nset Cells = 32, 16\nset Viscosity = 1\n"
  "set Convection = cui\nset Initial velocity = 0; 0\n"
  "subsection Time\nset Time step = 0.02\nset End time = 4\nend\n";

void
report(const std::string &what, const double value, const double exact)
{
  const bool ok = std::abs(value - exact) <= 1e-8 * std::abs(exact);
  if (dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0)
    {
      dealii::deallog << what << ": " << ifed_tests::yes(ok) << std::endl;
      std::cout << what << " " << value << " exact " << exact << "\n";
    }
}

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  if (dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0)
    ifed_tests::initlog();
  std::ostringstream quiet;
  const double       h               = 1.0 / 16;
  auto               poiseuille_flux = [&](const double G) {
    return G / 12.0 + h * h * G / 24.0;
  };
  {
    auto prm = ifed_tests::fluid_parameters(
      channel + "subsection Boundary\nset x- = open\nset x- pressure = 1\n"
                "set x+ = open\nend\n");
    ifed::fluid::NavierStokes<2> ns(prm, MPI_COMM_WORLD, quiet);
    ns.setup();
    ns.set_region_pressure(0, 3.0); // region 0 is the x- side
    ns.run(false);
    report("set_region_pressure: flux of the new pressure drop",
           ns.flux("x+"),
           poiseuille_flux(1.5));
  }
  {
    auto prm = ifed_tests::fluid_parameters(
      channel +
      "subsection Boundary\nset x- = periodic\nset x+ = periodic\nend\n");
    ifed::fluid::NavierStokes<2> ns(prm, MPI_COMM_WORLD, quiet);
    ns.setup();
    for (auto &f : ns.body_force()[0])
      f = 0.5;
    ns.run(false);
    // flux through a cross-section: the mean of u over the faces times the
    // height
    double                     s = 0;
    const ifed::fluid::Layout &L = ns.layout();
    ifed::fluid::Index3        b, e;
    L.owned_range(0, b, e);
    for (int j = b[1]; j < e[1]; ++j)
      for (int i = b[0]; i < e[0]; ++i)
        s += ns.state().u[0][L.index(i, j, 0)] * h / 32.0;
    MPI_Allreduce(MPI_IN_PLACE, &s, 1, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
    report("body_force: flux of the force-driven parabola",
           s,
           poiseuille_flux(0.5));
  }
  {
    auto prm = ifed_tests::fluid_parameters(
      channel + "subsection Boundary\nset x- = open\nset x+ = open\nend\n");
    ifed::fluid::NavierStokes<2> ns(prm, MPI_COMM_WORLD, quiet);
    ns.setup();
    for (auto &q : ns.divergence_source())
      q = 0.1;
    ns.run(false);
    report("divergence_source: net outflow equals the source integral",
           ns.flux("x+") + ns.flux("x-"),
           0.2);
  }
}
