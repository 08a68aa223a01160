// ifed-heart: hyperelastic tissue laws of the seed paper (and Guccione for the
// Land et al. 2015 benchmarks), one object per material id.
#ifndef ifed_structure_material_h
#define ifed_structure_material_h

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/tensor.h>

#include <string>
#include <vector>

namespace ifed
{
  namespace structure
  {
    using namespace dealii;

    /**
     * Orthonormal local material frame: fibre, sheet and sheet-normal
     * directions in the reference configuration.
     */
    struct FibreFrame
    {
      Tensor<1, 3> f;
      Tensor<1, 3> s;
      Tensor<1, 3> n;
    };

    /**
     * The strain-energy laws. All isotropic parts use the modified invariant
     * I1bar = J^{-2/3} tr C; the pseudo-invariants I4, I8 are not modified
     * (paper, Methods). Guccione is written in terms of the isochoric
     * Green-Lagrange strain Ebar = (Cbar - I)/2.
     */
    enum class Law
    {
      neo_hookean,     ///< W = a/2 (I1bar - 3)
      guccione,        ///< W = a/2 (exp(Q) - 1), Q in (f,s,n) components
      holzapfel_ogden, ///< orthotropic HO with dispersion (ventricles)
      augustin,        ///< transversely isotropic HO with dispersion (atria)
      hgo_murdock,     ///< two fibre families at +-theta_f (valves)
      chordae,         ///< a/2 (I1bar-3) + a_f/3 (I4f* - 1)^3
      linear_fibres, ///< a/2 (I1 - 3) + a_f/2 (I4f - 1), unmodified: P = a F +
                     ///< a_f F f (x) f
      st_venant_kirchhoff ///< a tr(E^2) + lambda/2 (tr E)^2, E = (C - I)/2: S =
                          ///< lambda tr(E) I + 2 a E
    };

    /**
     * Material constants in SI units (Pa, rad). Which entries a law reads is
     * documented in Material::declare_parameters().
     */
    struct MaterialParameters
    {
      Law         law      = Law::neo_hookean;
      std::string law_name = "neo_hookean";
      std::string preset   = "none";
      double      a        = 0;
      double      b        = 0;
      double      a_f      = 0;
      double      b_f      = 0;
      double      kappa_f  = 0;
      double      theta_f  = 0;
      double      a_s      = 0;
      double      b_s      = 0;
      double      kappa_s  = 0;
      double      a_fs     = 0;
      double      b_fs     = 0;
      double      b_t      = 0; ///< Guccione transverse exponent
      double lambda = 0; ///< Lame's first constant (st_venant_kirchhoff), Pa
      double beta   = 4.0e7; ///< volumetric modulus of U(J), Pa
      bool   tension_only = true;
      double prestrain_gamma_f =
        0; ///< constant active-strain-like fibre stretch - 1
      std::string activation = "none"; ///< none | ventricles | atria

      /** Small-strain shear modulus of the isotropic part (Pa). */
      double
      shear_modulus() const;
    };

    /**
     * One tissue law with its constants. Evaluates the total energy density
     *   W(F) = Wbar(F F_A^{-1}) + U(J) + T_a/2 (I4f - 1)
     * and, by forward-mode automatic differentiation (Sacado, second order),
     * the first Piola-Kirchhoff stress P = dW/dF and the tangent dP/dF.
     */
    class Material
    {
    public:
      explicit Material(const MaterialParameters &parameters);

      /** Declare the parameters of one material subsection. */
      static void
      declare_parameters(ParameterHandler &prm);

      /**
       * Read one material subsection (the caller has entered it). Fills a law
       * preset first, then overrides with every constant that is set to a
       * non-empty value. Throws a message naming @p where on bad input.
       */
      static MaterialParameters
      parse_parameters(ParameterHandler &prm, const std::string &where);

      /** Named presets of the paper's parameter table. */
      static std::vector<std::string>
      preset_names();

      /** Fill @p p with preset @p name (SI units). */
      static void
      apply_preset(const std::string &name, MaterialParameters &p);

      const MaterialParameters &
      get_parameters() const
      {
        return parameters;
      }

      /**
       * Strain energy density per reference volume.
       * @param F deformation gradient
       * @param frame reference fibre frame
       * @param gamma_f active fibre strain (active strain F_A), 0 if none
       * @param active_tension T_a of the active-stress model, Pa
       * Throws NonPhysicalDeformation if det F <= 0.
       */
      double
      energy(const Tensor<2, 3> &F,
             const FibreFrame   &frame,
             const double        gamma_f,
             const double        active_tension) const;

      /**
       * P = dW/dF; with @p in_plane_only only P_ab, a, b < 2 (plane strain:
       * 4 AD directions instead of 9; the other entries are 0).
       */
      Tensor<2, 3>
      stress(const Tensor<2, 3> &F,
             const FibreFrame   &frame,
             const double        gamma_f,
             const double        active_tension,
             const bool          in_plane_only = false) const;

      /** P and the tangent A_iJkL = dP_iJ / dF_kL. */
      void
      stress_and_tangent(const Tensor<2, 3> &F,
                         const FibreFrame   &frame,
                         const double        gamma_f,
                         const double        active_tension,
                         Tensor<2, 3>       &P,
                         Tensor<4, 3>       &A) const;

    private:
      /** The closed-form P of st_venant_kirchhoff and neo_hookean without
       * active strain or stress. */
      Tensor<2, 3>
      closed_form_stress(const Tensor<2, 3> &F, bool in_plane_only) const;

      MaterialParameters parameters;
    };

    /**
     * Thrown when a deformation is non-physical (det F <= 0 or a NaN): the
     * Newton solver catches it and cuts the load step.
     */
    class NonPhysicalDeformation : public std::runtime_error
    {
    public:
      using std::runtime_error::runtime_error;
    };

    /** Active strain shear parameter gamma_s = (1+gamma_f)^{-1/2} - 1. */
    inline double
    active_strain_gamma_s(const double gamma_f)
    {
      return 1.0 / std::sqrt(1.0 + gamma_f) - 1.0;
    }
  } // namespace structure
} // namespace ifed

#endif
