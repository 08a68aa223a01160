// ifed-heart: the volumetric energy of every tissue law, written once.
#ifndef ifed_structure_volumetric_energy_h
#define ifed_structure_volumetric_energy_h

#include <cmath>

namespace ifed
{
  namespace structure
  {
    /**
     * U(J) = beta (J ln J - J + 1) of the paper (Methods), and its first two
     * derivatives U' = beta ln J, U'' = beta / J (Pa). Number is double or
     * the automatic-differentiation type of the material laws.
     */
    struct VolumetricEnergy
    {
      template <typename Number>
      static Number
      energy(const double beta, const Number &J)
      {
        using std::log;
        return beta * (J * log(J) - J + 1.0);
      }
      static double
      first_derivative(const double beta, const double J)
      {
        return beta * std::log(J);
      }
      static double
      second_derivative(const double beta, const double J)
      {
        return beta / J;
      }
    };
  } // namespace structure
} // namespace ifed

#endif
