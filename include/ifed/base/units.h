// ifed-heart: unit conversions. Internally everything is SI.
#ifndef ifed_base_units_h
#define ifed_base_units_h

namespace ifed
{
  namespace units
  {
    constexpr double kPa  = 1.0e3;      ///< Pa per kPa
    constexpr double mmHg = 133.322387; ///< Pa per mmHg
    constexpr double mm   = 1.0e-3;     ///< m per mm
    constexpr double mL   = 1.0e-6;     ///< m^3 per mL
  }                                     // namespace units
} // namespace ifed

#endif
