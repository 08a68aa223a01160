// ifed-heart tests: build a fluid solver from .prm text.
#ifndef ifed_tests_fluid_helpers_h
#define ifed_tests_fluid_helpers_h

#include <deal.II/base/parameter_handler.h>

#include <ifed/fluid/fluid_parameters.h>
#include <ifed/fluid/navier_stokes.h>

#include <sstream>
#include <string>

namespace ifed_tests
{
  inline ifed::fluid::FluidParameters
  fluid_parameters(const std::string &text)
  {
    dealii::ParameterHandler prm;
    ifed::fluid::FluidParameters::declare_parameters(prm);
    prm.parse_input_from_string("subsection Fluid\n" + text + "\nend\n");
    ifed::fluid::FluidParameters p;
    p.parse_parameters(prm);
    p.write_vtu = false;
    return p;
  }

  /** The 2D Taylor-Green vortex (nu = 0.1 by default) on N^2 cells, CFL 0.25,
   * to t = 1. */
  inline std::string
  taylor_green_2d(const int          N,
                  const std::string &convection = "centred",
                  const double       nu         = 0.1)
  {
    std::ostringstream s;
    s << "set Dimension = 2\nset Domain upper = 6.283185307179586, "
         "6.283185307179586\n"
      << "set Cells = " << N << ", " << N << "\nset Viscosity = " << nu
      << "\nset Convection = " << convection << "\n"
      << "set Initial velocity = sin(x)*cos(y); -cos(x)*sin(y)\n"
      << "subsection Time\nset Time step = " << 0.25 * 6.283185307179586 / N
      << "\nset End time = 1\nend\n"
      << "subsection Boundary\nset x- = periodic\nset x+ = periodic\nset y- = "
         "periodic\nset y+ = periodic\nend\n"
      << "subsection Exact solution\n"
      << "set Velocity = sin(x)*cos(y)*exp(-2*nu*t); "
         "-cos(x)*sin(y)*exp(-2*nu*t)\n"
      << "set Pressure = 0.25*rho*(cos(2*x)+cos(2*y))*exp(-4*nu*t)\nend\n";
    return s.str();
  }

  /** The 3D Beltrami (ABC) flow (nu = 0.1) on N^3 cells, CFL 0.5, to t = 0.5.
   */
  inline std::string
  beltrami_3d(const int N)
  {
    std::ostringstream s;
    s << "set Dimension = 3\nset Domain upper = 6.283185307179586, "
         "6.283185307179586, 6.283185307179586\n"
      << "set Cells = " << N << ", " << N << ", " << N
      << "\nset Viscosity = 0.1\nset Convection = centred\n"
      << "set Initial velocity = sin(z)+cos(y); sin(x)+cos(z); sin(y)+cos(x)\n"
      << "subsection Time\nset Time step = " << 0.25 * 6.283185307179586 / N
      << "\nset End time = 0.5\nend\n"
      << "subsection Boundary\nset x- = periodic\nset x+ = periodic\nset y- = "
         "periodic\nset y+ = periodic\n"
      << "set z- = periodic\nset z+ = periodic\nend\n"
      << "subsection Exact solution\n"
      << "set Velocity = (sin(z)+cos(y))*exp(-nu*t); "
         "(sin(x)+cos(z))*exp(-nu*t); (sin(y)+cos(x))*exp(-nu*t)\n"
      << "set Pressure = "
         "-0.5*rho*((sin(z)+cos(y))^2+(sin(x)+cos(z))^2+(sin(y)+cos(x))^2)*exp("
         "-2*nu*t)\nend\n";
    return s.str();
  }
} // namespace ifed_tests

#endif
