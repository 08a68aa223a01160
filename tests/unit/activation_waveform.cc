// The activation waveform against its closed form at chosen times (values
// computed by hand from the branches), periodicity, the sign convention
// (fibres shorten), and det F_A = 1 of the volume-preserving active strain.
#include <ifed/structure/activation.h>
#include <ifed/structure/material.h>

#include "../tests.h"

using namespace ifed::structure;

int
main()
{
  ifed_tests::initlog();
  const ActivationWaveform v = ActivationWaveform::chamber("ventricles");
  const ActivationWaveform a = ActivationWaveform::chamber("atria");
  // Ventricles: t_delay 0.18, t_peak 0.45, plateau 0.01, drop 0.3, max 0.3.
  // t = 0.405: tau = 0.225 = t_peak/2, g = 1/2 - 1/2 cos(pi/2) = 0.5.
  // t = 0.635: plateau, g = 1. t = 0.79: 0.15 into the drop, g = 0.5.
  // t = 0.95: after the drop, g = 0. t = 0.1: before the delay, g = 0.
  dealii::deallog << "ventricles g: " << v.g(0.1) << ' ' << v.g(0.405) << ' '
                  << v.g(0.635) << ' ' << v.g(0.79) << ' ' << v.g(0.95)
                  << std::endl;
  // Atria: delay 0, t_peak 0.2: g(0.1) = 0.5, g(0.205) = 1, g(0.335) = 0.5.
  dealii::deallog << "atria g: " << a.g(0.1) << ' ' << a.g(0.205) << ' '
                  << a.g(0.335) << ' ' << a.g(0.6) << std::endl;
  double periodic = 0, bounded_ok = 1, continuity = 0;
  for (unsigned int i = 0; i < 2000; ++i)
    {
      const double t = i * 0.0005;
      // t + 3 differs from t by round-off of order 1e-15 after fmod;
      // with max|g'| ~ 5 /s that bounds the difference by 1e-14.
      periodic = std::max(periodic, std::abs(v.g(t) - v.g(t + 3.0)));
      if (v.g(t) < 0 || v.g(t) > 1)
        bounded_ok = 0;
      // g is continuous: steps of 0.5 ms change it by at most
      // max|g'| dt = pi/(2 t_drop) dt = 2.6e-3 (ventricles, drop branch).
      continuity = std::max(continuity, std::abs(v.g(t + 0.0005) - v.g(t)));
    }
  dealii::deallog << "periodic: " << ifed_tests::ok(periodic < 1e-12)
                  << ", within [0,1]: " << ifed_tests::ok(bounded_ok)
                  << ", continuous: " << ifed_tests::ok(continuity < 2.7e-3)
                  << std::endl;
  // Peak contraction shortens the fibres by 30 %: gamma_f = -0.3, and the
  // cross-fibre strain gamma_s = (1 + gamma_f)^{-1/2} - 1 = 0.195229...
  const double gf = v.gamma_f(0.635);
  const double gs = active_strain_gamma_s(gf);
  dealii::deallog << "peak gamma_f " << gf << ", gamma_s " << gs
                  << ", det F_A = (1+gf)(1+gs)^2 = "
                  << (1 + gf) * (1 + gs) * (1 + gs) << std::endl;
  return 0;
}
