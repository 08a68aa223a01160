// The solver options that trade cost, not accuracy: Solver/Multigrid
// precision (double | single velocity | single) and Solver/Extrapolated
// initial guess (true | false) change how FGMRES gets to its tolerance, not
// the answer. Every combination is run on a 2D Taylor-Green vortex (periodic,
// 32^2, 41 steps to t = 1, nu = 0.1) and on a 2D channel with a pulsatile
// pressure inlet and an open outlet (walls, open sides; 32 x 16, nu = 0.01):
//  - u and p of every other combination agree with the reference (double,
//    no extrapolation; it is not compared with itself) to 1e-8
//    relative to max |u| and max |p|: each step solves to 1e-11 relative to
//    its right-hand side (FGMRES Tolerance), and over the run the
//    differences stay far below 1e-8 (measured: up to 1.1e-10 for u and
//    3.3e-10 for p, on 1 and 2 ranks);
//  - the extrapolated guess needs no more FGMRES iterations over the run
//    than the previous step's solution (measured: 68 against 79 on the
//    vortex, 402 against 418 in the channel; a guess extrapolated with the
//    wrong sign needs 86 and 465 and fails this).
#include <cmath>
#include <iostream>

#include "../tests.h"
#include "fluid_helpers.h"

using namespace ifed::fluid;

struct Result
{
  std::array<std::vector<double>, 3> u;
  std::vector<double>                p;
  double                             iterations = 0;
};

template <int dim>
Result
run(const std::string &text,
    const std::string &precision,
    const bool         extrapolate)
{
  std::ostringstream quiet;
  const auto         prm = ifed_tests::fluid_parameters(
    text + "subsection Solver\nset Multigrid precision = " + precision +
    "\nset Extrapolated initial guess = " + (extrapolate ? "true" : "false") +
    "\nend\n");
  NavierStokes<dim> ns(prm, MPI_COMM_WORLD, quiet);
  ns.setup();
  ns.run(false);
  Result r;
  r.u = ns.state().u;
  r.p = ns.state().p;
  ifed::Summary summary;
  ns.fill_summary(summary);
  r.iterations =
    summary.get("krylov_iterations_mean") * summary.get("fluid_steps");
  return r;
}

// max over owned entries of |a - b| / max |b|, velocity (c >= 0) or pressure (c
// = -1)
double
difference(const Layout      &L,
           const unsigned int dim,
           const Result      &a,
           const Result      &b,
           const bool         pressure)
{
  double d = 0, s = 0;
  for (int c = pressure ? -1 : 0; c < (pressure ? 0 : int(dim)); ++c)
    {
      Index3 lb, le;
      L.owned_range(c, lb, le);
      const auto &x = c < 0 ? a.p : a.u[c];
      const auto &y = c < 0 ? b.p : b.u[c];
      for (int k = lb[2]; k < le[2]; ++k)
        for (int j = lb[1]; j < le[1]; ++j)
          for (int i = lb[0]; i < le[0]; ++i)
            {
              const std::size_t m = L.index(i, j, k);
              d                   = std::max(d, std::abs(x[m] - y[m]));
              s                   = std::max(s, std::abs(y[m]));
            }
    }
  MPI_Allreduce(MPI_IN_PLACE, &d, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  MPI_Allreduce(MPI_IN_PLACE, &s, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  return d / s;
}

void
check(const std::string &name, const std::string &text, const bool root)
{
  const Result reference = run<2>(text, "double", false);
  // the layout of the runs (the same on every run)
  std::ostringstream quiet;
  NavierStokes<2> ns(ifed_tests::fluid_parameters(text), MPI_COMM_WORLD, quiet);
  ns.setup();
  const Layout &L = ns.layout();
  for (const std::string precision : {"double", "single velocity", "single"})
    {
      double its[2] = {0, 0};
      for (const bool extrapolate : {false, true})
        {
          // double without extrapolation IS the reference: comparing it with
          // itself could not fail, so it prints no line; it only gives the
          // iteration count that the extrapolated double run is checked against
          if (precision == "double" && !extrapolate)
            {
              its[0] = reference.iterations;
              if (root)
                std::cout << name << " " << precision << " " << extrapolate
                          << " (reference) its " << reference.iterations
                          << "\n";
              continue;
            }
          const Result r   = run<2>(text, precision, extrapolate);
          const double du  = difference(L, 2, r, reference, false),
                       dp  = difference(L, 2, r, reference, true);
          its[extrapolate] = r.iterations;
          if (root)
            {
              dealii::deallog << name << ", " << precision
                              << (extrapolate ? ", extrapolated" : ", previous")
                              << ": u, p = reference to 1e-8 "
                              << ifed_tests::yes(du <= 1e-8 && dp <= 1e-8)
                              << std::endl;
              std::cout << name << " " << precision << " " << extrapolate
                        << " du " << du << " dp " << dp << " its "
                        << r.iterations << "\n";
            }
        }
      if (root)
        dealii::deallog << name << ", " << precision
                        << ": extrapolated guess needs <= iterations "
                        << ifed_tests::yes(its[1] <= its[0]) << std::endl;
    }
}

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const bool                               root =
    dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0;
  if (root)
    ifed_tests::initlog();
  check("Taylor-Green 32^2", ifed_tests::taylor_green_2d(32), root);
  const std::string channel =
    "set Dimension = 2\nset Domain upper = 2, 1\nset Cells = 32, 16\nset "
    "Viscosity = 0.01\n"
    "subsection Time\nset Time step = 0.005\nset End time = 0.4\nend\n"
    "subsection Boundary\nset x- = open\nset x- pressure = "
    "0.05*(1+sin(2*pi*t/0.4))\nset x+ = open\nend\n";
  check("pulsatile channel 32x16", channel, root);
}
