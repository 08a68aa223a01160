// ifed-heart: the paper's active-strain waveform per chamber.
#ifndef ifed_structure_activation_h
#define ifed_structure_activation_h

#include <string>

namespace ifed
{
  namespace structure
  {
    /**
     * Activation g(t) in [0, 1] of the paper (Methods, "Active contraction"),
     * periodic with the heart period T. The printed branch conditions are
     * misprinted ("t - t_delay < t_delay"); this is their evident intent,
     * with tau = (t mod T) - t_delay:
     *   0                                        tau < 0
     *   1/2 - 1/2 cos(pi tau / t_peak)           0 <= tau < t_peak
     *   1                                        t_peak <= tau <= t_peak +
     * t_plateau 1/2 + 1/2 cos(pi (tau - t_peak - t_plateau) / t_drop)   for the
     * next t_drop 0                                        afterwards. The
     * fibre active strain is gamma_f(t) = -gamma_max g(t): the paper prints F_A
     * = I + gamma_f e_f (x) e_f with gamma_f = +0.3, which would lengthen the
     * fibres; contraction (fibres shorten) needs the minus sign.
     */
    struct ActivationWaveform
    {
      double period    = 1.0;
      double t_delay   = 0.0;
      double t_peak    = 0.2;
      double t_plateau = 0.01;
      double t_drop    = 0.25;
      double gamma_max = 0.08;

      /** The paper's table: "ventricles" or "atria". */
      static ActivationWaveform
      chamber(const std::string &name);

      double
      g(const double t) const;

      /** gamma_f(t) = -gamma_max g(t) (negative: fibres shorten). */
      double
      gamma_f(const double t) const
      {
        return -gamma_max * g(t);
      }
    };
  } // namespace structure
} // namespace ifed

#endif
