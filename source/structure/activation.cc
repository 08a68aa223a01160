// ifed-heart: activation waveform.
#include <ifed/base/exceptions.h>
#include <ifed/structure/activation.h>

#include <cmath>

namespace ifed
{
  namespace structure
  {
    ActivationWaveform
    ActivationWaveform::chamber(const std::string &name)
    {
      ActivationWaveform w;
      if (name == "atria")
        {
          w.t_delay   = 0.0;
          w.t_peak    = 0.2;
          w.t_plateau = 0.01;
          w.t_drop    = 0.25;
          w.gamma_max = 0.08;
        }
      else if (name == "ventricles")
        {
          w.t_delay   = 0.18;
          w.t_peak    = 0.45;
          w.t_plateau = 0.01;
          w.t_drop    = 0.3;
          w.gamma_max = 0.3;
        }
      else
        throw InputError("unknown activation waveform <" + name +
                         ">; allowed: ventricles|atria");
      return w;
    }

    double
    ActivationWaveform::g(const double t) const
    {
      const double pi = 3.14159265358979323846;
      double       tm = std::fmod(t, period);
      if (tm < 0)
        tm += period;
      const double tau = tm - t_delay;
      if (tau < 0)
        return 0.0;
      if (tau < t_peak)
        return 0.5 - 0.5 * std::cos(pi * tau / t_peak);
      if (tau <= t_peak + t_plateau)
        return 1.0;
      if (tau < t_peak + t_plateau + t_drop)
        return 0.5 + 0.5 * std::cos(pi * (tau - t_peak - t_plateau) / t_drop);
      return 0.0;
    }
  } // namespace structure
} // namespace ifed
