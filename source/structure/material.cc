// ifed-heart: tissue laws, evaluated once as a templated energy and
// differentiated twice by Sacado forward-mode AD (the St Venant-Kirchhoff and
// neo-Hookean stresses also in closed form, checked against the AD).
#include <deal.II/base/symmetric_tensor.h>

#include <ifed/base/exceptions.h>
#include <ifed/base/units.h>
#include <ifed/structure/material.h>
#include <ifed/structure/volumetric_energy.h>

#include <array>
#include <cmath>
#include <map>
#include <sstream>
#include <type_traits>

#include "material_presets.h"
#include <Sacado.hpp>

namespace ifed
{
  namespace structure
  {
    using namespace internal;

    namespace
    {
      using AD1 = Sacado::Fad::SFad<double, 9>;
      using AD2 = Sacado::Fad::SFad<AD1, 9>;
      using AD_plane =
        Sacado::Fad::SFad<double, 4>; ///< dW/dF_ab, a, b < 2 only

      inline double
      value_of(const double x)
      {
        return x;
      }
      inline double
      value_of(const AD1 &x)
      {
        return x.val();
      }
      inline double
      value_of(const AD_plane &x)
      {
        return x.val();
      }
      inline double
      value_of(const AD2 &x)
      {
        return x.val().val();
      }

      // x^c and exp(x) for a double or a (nested) Sacado Fad with the
      // function evaluated once per level (Sacado's pow and exp evaluate it
      // again for every derivative component): r = f(v) + f'(v) (x - v) at
      // the value v has the value f(v) exactly and the derivatives f' dx,
      // to every order, since f(v) and f'(v) carry v's own derivatives.

      /** x^c, one pow per level. */
      template <typename N>
      N
      power(const N &x, const double c)
      {
        if constexpr (std::is_same_v<N, double>)
          return std::pow(x, c);
        else
          {
            using V   = std::decay_t<decltype(x.val())>;
            const V v = x.val();
            const V p = power<V>(v, c);
            const V d = c * p / v;
            return N(p + d * (x - v));
          }
      }

      /** exp(x), one exp per level. */
      template <typename N>
      N
      exponential(const N &x)
      {
        if constexpr (std::is_same_v<N, double>)
          return std::exp(x);
        else
          {
            using V   = std::decay_t<decltype(x.val())>;
            const V v = x.val();
            const V e = exponential<V>(v);
            return N(e + e * (x - v));
          }
      }

      template <typename N>
      using Mat3 = std::array<std::array<N, 3>, 3>;

      /** a . C b for C symmetric-ish, a and b plain vectors. */
      template <typename N>
      N
      quad(const Mat3<N> &C, const Tensor<1, 3> &a, const Tensor<1, 3> &b)
      {
        N r = 0.0;
        for (unsigned int i = 0; i < 3; ++i)
          for (unsigned int j = 0; j < 3; ++j)
            r += a[i] * C[i][j] * b[j];
        return r;
      }

      /**
       * The total energy density. F is the full deformation gradient.
       */
      template <typename N>
      N
      energy_density(const MaterialParameters &m,
                     const Mat3<N>            &F,
                     const FibreFrame         &fr,
                     const double              gamma_f,
                     const double              active_tension)
      {
        using std::exp;
        using std::log;
        using std::pow;

        const N J = F[0][0] * (F[1][1] * F[2][2] - F[1][2] * F[2][1]) -
                    F[0][1] * (F[1][0] * F[2][2] - F[1][2] * F[2][0]) +
                    F[0][2] * (F[1][0] * F[2][1] - F[1][1] * F[2][0]);
        const double Jv = value_of(J);
        if (!(Jv > 0.0) || !std::isfinite(Jv))
          throw NonPhysicalDeformation("non-physical deformation: det F = " +
                                       std::to_string(Jv));

        // Total right Cauchy-Green tensor, for the active-stress term.
        Mat3<N> C;
        for (unsigned int i = 0; i < 3; ++i)
          for (unsigned int j = 0; j < 3; ++j)
            {
              C[i][j] = 0.0;
              for (unsigned int k = 0; k < 3; ++k)
                C[i][j] += F[k][i] * F[k][j];
            }

        // Elastic right Cauchy-Green tensor C_E = F_A^{-T} C F_A^{-1} with
        // F_A^{-1} = (1+gf)^{-1} f(x)f + (1+gs)^{-1} (I - f(x)f), det F_A = 1.
        Mat3<N> CE = C;
        if (gamma_f != 0.0)
          {
            const double gs = active_strain_gamma_s(gamma_f);
            double       Ainv[3][3];
            for (unsigned int i = 0; i < 3; ++i)
              for (unsigned int j = 0; j < 3; ++j)
                Ainv[i][j] = (1.0 / (1.0 + gamma_f) - 1.0 / (1.0 + gs)) *
                               fr.f[i] * fr.f[j] +
                             (i == j ? 1.0 / (1.0 + gs) : 0.0);
            for (unsigned int i = 0; i < 3; ++i)
              for (unsigned int j = 0; j < 3; ++j)
                {
                  CE[i][j] = 0.0;
                  for (unsigned int k = 0; k < 3; ++k)
                    for (unsigned int l = 0; l < 3; ++l)
                      CE[i][j] += Ainv[k][i] * C[k][l] * Ainv[l][j];
                }
          }

        // the modified invariant, for the laws built on it (the power of J is
        // most of the cost of a plane-strain St Venant-Kirchhoff stress)
        const bool isochoric =
          m.law != Law::st_venant_kirchhoff && m.law != Law::linear_fibres;
        const N J23   = isochoric ? N(power<N>(J, -2.0 / 3.0)) : N(1.0);
        const N I1bar = J23 * (CE[0][0] + CE[1][1] + CE[2][2]);

        N W = 0.0;
        switch (m.law)
          {
            case Law::neo_hookean:
              W = 0.5 * m.a * (I1bar - 3.0);
              break;

            case Law::guccione:
              {
                // Isochoric Green-Lagrange strain in the (f, s, n) frame.
                Mat3<N> Cbar;
                for (unsigned int i = 0; i < 3; ++i)
                  for (unsigned int j = 0; j < 3; ++j)
                    Cbar[i][j] = J23 * CE[i][j];
                const N Eff = 0.5 * (quad(Cbar, fr.f, fr.f) - 1.0);
                const N Ess = 0.5 * (quad(Cbar, fr.s, fr.s) - 1.0);
                const N Enn = 0.5 * (quad(Cbar, fr.n, fr.n) - 1.0);
                const N Efs = 0.5 * quad(Cbar, fr.f, fr.s);
                const N Efn = 0.5 * quad(Cbar, fr.f, fr.n);
                const N Esn = 0.5 * quad(Cbar, fr.s, fr.n);
                const N Q   = m.b_f * Eff * Eff +
                            m.b_t * (Ess * Ess + Enn * Enn + 2.0 * Esn * Esn) +
                            2.0 * m.b_fs * (Efs * Efs + Efn * Efn);
                W = 0.5 * m.a * (exponential<N>(Q) - 1.0);
                break;
              }

            case Law::holzapfel_ogden:
            case Law::augustin:
              {
                W = m.a / (2.0 * m.b) *
                    (exponential<N>(m.b * (I1bar - 3.0)) - 1.0);
                auto family = [&](const Tensor<1, 3> &e,
                                  const double        ai,
                                  const double        bi,
                                  const double        kappa) -> N {
                  N I4 = quad(CE, e, e);
                  if (m.tension_only && value_of(I4) < 1.0)
                    I4 = 1.0;
                  const N E = kappa * I1bar + (1.0 - 3.0 * kappa) * I4 - 1.0;
                  return ai / (2.0 * bi) * (exponential<N>(bi * E * E) - 1.0);
                };
                W += family(fr.f, m.a_f, m.b_f, m.kappa_f);
                if (m.law == Law::holzapfel_ogden)
                  {
                    W += family(fr.s, m.a_s, m.b_s, m.kappa_s);
                    const N I8 = quad(CE, fr.f, fr.s);
                    W += m.a_fs / (2.0 * m.b_fs) *
                         (exponential<N>(m.b_fs * I8 * I8) - 1.0);
                  }
                break;
              }

            case Law::hgo_murdock:
              {
                W = m.a * (exponential<N>(m.b * (I1bar - 3.0)) - 1.0);
                for (const double sign : {1.0, -1.0})
                  {
                    const Tensor<1, 3> e = std::cos(m.theta_f) * fr.f +
                                           sign * std::sin(m.theta_f) * fr.s;
                    N I4 = quad(CE, e, e);
                    if (m.tension_only && value_of(I4) < 1.0)
                      I4 = 1.0;
                    W +=
                      m.a_f / (2.0 * m.b_f) *
                      (exponential<N>(m.b_f * (I4 - 1.0) * (I4 - 1.0)) - 1.0);
                  }
                break;
              }

            case Law::chordae:
              {
                N I4 = quad(CE, fr.f, fr.f);
                if (m.tension_only && value_of(I4) < 1.0)
                  I4 = 1.0;
                W = 0.5 * m.a * (I1bar - 3.0) +
                    m.a_f / 3.0 * (I4 - 1.0) * (I4 - 1.0) * (I4 - 1.0);
                break;
              }

            case Law::linear_fibres:
              // Peskin's linear fibres of zero rest length (the classic IB
              // elasticity, IBAMR's ring examples): the unmodified invariants,
              // in tension and in compression
              W = 0.5 * m.a * (CE[0][0] + CE[1][1] + CE[2][2] - 3.0) +
                  0.5 * m.a_f * (quad(CE, fr.f, fr.f) - 1.0);
              break;

            case Law::st_venant_kirchhoff:
              {
                // the Green-Lagrange strain of the full (not isochoric) C:
                // the law carries its own volumetric response through lambda
                N trE = 0.0, trE2 = 0.0;
                for (unsigned int i = 0; i < 3; ++i)
                  {
                    trE += 0.5 * (CE[i][i] - 1.0);
                    for (unsigned int j = 0; j < 3; ++j)
                      {
                        const N Eij = 0.5 * (CE[i][j] - (i == j ? 1.0 : 0.0));
                        trE2 += Eij * Eij;
                      }
                  }
                W = m.a * trE2 + 0.5 * m.lambda * trE * trE;
                break;
              }
          }

        if (m.beta != 0.0)
          W += VolumetricEnergy::energy(m.beta, J);

        // Active stress S_a = T_a f0 (x) f0  <=>  W_a = T_a/2 (I4f - 1),
        // with the total (not elastic) I4f, as in Land et al. 2015.
        if (active_tension != 0.0)
          W += 0.5 * active_tension * (quad(C, fr.f, fr.f) - 1.0);

        if (!std::isfinite(value_of(W)))
          throw NonPhysicalDeformation("non-finite strain energy");
        return W;
      }

      const std::map<std::string, Law> &
      law_names()
      {
        static const std::map<std::string, Law> names = {
          {"neo_hookean", Law::neo_hookean},
          {"guccione", Law::guccione},
          {"holzapfel_ogden", Law::holzapfel_ogden},
          {"augustin", Law::augustin},
          {"hgo_murdock", Law::hgo_murdock},
          {"chordae", Law::chordae},
          {"linear_fibres", Law::linear_fibres},
          {"st_venant_kirchhoff", Law::st_venant_kirchhoff}};
        return names;
      }

      std::string
      joined_keys(const std::vector<std::string> &keys)
      {
        std::string s;
        for (const auto &k : keys)
          s += (s.empty() ? "" : "|") + k;
        return s;
      }
    } // namespace

    double
    MaterialParameters::shear_modulus() const
    {
      switch (law)
        {
          case Law::neo_hookean:
          case Law::chordae:
          case Law::holzapfel_ogden:
          case Law::augustin:
            return a;
          case Law::hgo_murdock:
            return 2.0 * a * b;
          case Law::linear_fibres:
            return a > 0 ? a : a_f;
          case Law::st_venant_kirchhoff:
            return a;
          case Law::guccione:
            return 0.5 * a * b_t;
        }
      return a;
    }

    Material::Material(const MaterialParameters &parameters)
        : parameters(parameters)
    {
    }

    std::vector<std::string>
    Material::preset_names()
    {
      std::vector<std::string> names;
      for (const auto &p : presets())
        names.push_back(p.first);
      return names;
    }

    void
    Material::apply_preset(const std::string &name, MaterialParameters &p)
    {
      const auto it = presets().find(name);
      require(it != presets().end(),
              "unknown material preset <" + name + ">; allowed: none|" +
                joined_keys(preset_names()));
      const Preset &q = it->second;
      p.law           = q.law;
      for (const auto &l : law_names())
        if (l.second == q.law)
          p.law_name = l.first;
      p.preset            = name;
      p.a                 = q.a * units::kPa;
      p.b                 = q.b;
      p.a_f               = q.a_f * units::kPa;
      p.b_f               = q.b_f;
      p.kappa_f           = q.kappa_f;
      p.theta_f           = q.theta_f;
      p.a_s               = q.a_s * units::kPa;
      p.b_s               = q.b_s;
      p.kappa_s           = q.kappa_s;
      p.a_fs              = q.a_fs * units::kPa;
      p.b_fs              = q.b_fs;
      p.b_t               = q.b_t;
      p.tension_only      = q.tension_only;
      p.prestrain_gamma_f = q.gamma_prestrain;
      p.activation        = q.activation;
    }

    void
    Material::declare_parameters(ParameterHandler &prm)
    {
      std::vector<std::string> preset_list = preset_names();
      prm.declare_entry(
        "Preset",
        "none",
        Patterns::Selection("none|" + joined_keys(preset_list)),
        "A named row of the paper's parameter table (or a Land 2015 "
        "benchmark material). It sets the law and every constant; any "
        "constant below that is not empty overrides it.");
      std::vector<std::string> laws;
      for (const auto &l : law_names())
        laws.push_back(l.first);
      prm.declare_entry(
        "Law",
        "",
        Patterns::Anything(),
        "Strain-energy law, one of " + joined_keys(laws) +
          ". Empty: the preset's law. linear_fibres: W = a/2 (I1 - 3) + "
          "a_f/2 (I4f - 1) + U(J) in the unmodified invariants, P = a F + a_f "
          "F f f^T "
          "(Peskin's linear fibres of zero rest length). st_venant_kirchhoff: "
          "W = a tr(E^2) + "
          "lambda/2 (tr E)^2 with E = (C - I)/2 (a = mu; Beta must be 0: "
          "lambda is its bulk "
          "response).");
      const char *constants[][2] = {
        {"a", "isotropic stiffness a (Guccione: C), kPa"},
        {"b", "isotropic exponent b, dimensionless"},
        {"a_f", "fibre stiffness a_f, kPa"},
        {"b_f", "fibre exponent b_f (Guccione: b_f), dimensionless"},
        {"kappa_f", "fibre dispersion kappa_f in [0, 1/3]"},
        {"theta_f", "HGO fibre family angle theta_f, rad"},
        {"a_s", "sheet stiffness a_s, kPa"},
        {"b_s", "sheet exponent b_s"},
        {"kappa_s", "sheet dispersion kappa_s in [0, 1/3]"},
        {"a_fs", "fibre-sheet stiffness a_fs, kPa"},
        {"b_fs", "fibre-sheet exponent b_fs (Guccione: b_fs)"},
        {"b_t", "Guccione transverse exponent b_t"},
        {"lambda",
         "Lame constant lambda of st_venant_kirchhoff (2 mu nu / (1 - 2 nu)), "
         "kPa"}};
      for (const auto &c : constants)
        prm.declare_entry(c[0],
                          "",
                          Patterns::Anything(),
                          std::string(c[1]) +
                            ". Empty: the preset's value (0 without preset).");
      prm.declare_entry("Beta",
                        "4.0e4",
                        Patterns::Double(),
                        "Bulk modulus beta of U(J) = beta (J ln J - J + 1), "
                        "kPa. Must be > 0 (>= 0 for linear_fibres).");
      prm.declare_entry("Fibres tension only",
                        "",
                        Patterns::Anything(),
                        "true: fibre families bear load only when stretched "
                        "(I4* = max(I4, 1)). Empty: the preset's choice "
                        "(true for valves and chordae, false otherwise).");
      prm.declare_entry("Prestrain gamma_f",
                        "",
                        Patterns::Anything(),
                        "Constant active-strain-like fibre strain gamma_f of "
                        "this material (chordae prestrain, paper: 0.15 "
                        "stretches the fibre by 15 %). Empty: the preset's.");
      prm.declare_entry(
        "Activation",
        "",
        Patterns::Anything(),
        "Active contraction waveform of this material: none|ventricles|atria. "
        "Empty: the preset's (ventricles and atria presets contract).");
    }

    namespace
    {
      void
      parse_preset_and_law(ParameterHandler   &prm,
                           const std::string  &where,
                           MaterialParameters &p)
      {
        const std::string preset = prm.get("Preset");
        if (preset != "none")
          Material::apply_preset(preset, p);

        const std::string law = prm.get("Law");
        if (!law.empty())
          {
            const auto               it = law_names().find(law);
            std::vector<std::string> laws;
            for (const auto &l : law_names())
              laws.push_back(l.first);
            require(it != law_names().end(),
                    where + "/Law: unknown law <" + law +
                      ">; allowed: " + joined_keys(laws));
            p.law      = it->second;
            p.law_name = law;
          }
        require(preset != "none" || !law.empty(),
                where + ": neither <Preset> nor <Law> is set; set one of them");
      }

      /** The constants, Beta, Fibres tension only and Activation. */
      void
      parse_constants(ParameterHandler   &prm,
                      const std::string  &where,
                      MaterialParameters &p)
      {
        auto read_double =
          [&](const std::string &key, double &target, const double scale) {
            const std::string v = prm.get(key);
            if (v.empty())
              return;
            std::istringstream in(v);
            double             x;
            in >> x;
            require(!in.fail() && in.eof() && std::isfinite(x),
                    where + "/" + key + ": <" + v + "> is not a number");
            target = x * scale;
          };
        read_double("a", p.a, units::kPa);
        read_double("b", p.b, 1);
        read_double("a_f", p.a_f, units::kPa);
        read_double("b_f", p.b_f, 1);
        read_double("kappa_f", p.kappa_f, 1);
        read_double("theta_f", p.theta_f, 1);
        read_double("a_s", p.a_s, units::kPa);
        read_double("b_s", p.b_s, 1);
        read_double("kappa_s", p.kappa_s, 1);
        read_double("a_fs", p.a_fs, units::kPa);
        read_double("b_fs", p.b_fs, 1);
        read_double("b_t", p.b_t, 1);
        read_double("lambda", p.lambda, units::kPa);
        read_double("Prestrain gamma_f", p.prestrain_gamma_f, 1);
        p.beta = prm.get_double("Beta") * units::kPa;

        const std::string t = prm.get("Fibres tension only");
        if (!t.empty())
          {
            require(t == "true" || t == "false",
                    where + "/Fibres tension only: <" + t +
                      "> is not true|false");
            p.tension_only = (t == "true");
          }
        const std::string act = prm.get("Activation");
        if (!act.empty())
          {
            require(act == "none" || act == "ventricles" || act == "atria",
                    where + "/Activation: <" + act +
                      "> is not one of none|ventricles|atria");
            p.activation = act;
          }
      }

      void
      check_admissibility(const MaterialParameters &p, const std::string &where)
      {
        // Physical admissibility: each law's stiffness and exponent must be
        // positive where the law divides by or exponentiates with them.
        auto positive = [&](const double v, const char *name) {
          require(v > 0.0,
                  where + "/" + name + ": must be > 0 for law " + p.law_name);
        };
        if (p.law == Law::st_venant_kirchhoff)
          {
            positive(p.a, "a (kPa)");
            require(
              p.lambda >= 0,
              where +
                "/lambda (kPa): must be >= 0 for law st_venant_kirchhoff");
            require(p.beta == 0,
                    where +
                      "/Beta (kPa): must be 0 for law st_venant_kirchhoff "
                      "(lambda is its bulk "
                      "response; U(J) would add to it)");
          }
        else if (p.law == Law::linear_fibres)
          {
            // no volumetric energy needed (Beta = 0), and either part may be
            // off
            require(
              p.a >= 0 && p.a_f >= 0 && p.a + p.a_f > 0,
              where +
                ": law linear_fibres needs a >= 0 and a_f >= 0, not both 0");
            require(p.beta >= 0,
                    where + "/Beta (kPa): must be >= 0 for law linear_fibres");
          }
        else
          {
            positive(p.a, "a (kPa)");
            positive(p.beta, "Beta (kPa)");
          }
        switch (p.law)
          {
            case Law::linear_fibres:
            case Law::st_venant_kirchhoff:
              break;
            case Law::guccione:
              positive(p.b_f, "b_f");
              positive(p.b_t, "b_t");
              positive(p.b_fs, "b_fs");
              break;
            case Law::holzapfel_ogden:
              positive(p.b_s, "b_s");
              positive(p.b_fs, "b_fs");
              require(p.a_s >= 0 && p.a_fs >= 0,
                      where + ": a_s and a_fs must be >= 0");
              require(p.kappa_s >= 0 && p.kappa_s <= 1.0 / 3.0,
                      where + "/kappa_s must lie in [0, 1/3]");
              [[fallthrough]];
            case Law::augustin:
              positive(p.b, "b");
              positive(p.b_f, "b_f");
              require(p.a_f >= 0, where + "/a_f must be >= 0");
              require(p.kappa_f >= 0 && p.kappa_f <= 1.0 / 3.0,
                      where + "/kappa_f must lie in [0, 1/3]");
              break;
            case Law::hgo_murdock:
              positive(p.b, "b");
              positive(p.b_f, "b_f");
              require(p.a_f >= 0, where + "/a_f must be >= 0");
              break;
            case Law::chordae:
              require(p.a_f >= 0, where + "/a_f must be >= 0");
              break;
            case Law::neo_hookean:
              break;
          }
        require(p.prestrain_gamma_f > -1.0,
                where + "/Prestrain gamma_f must be > -1");
      }
    } // namespace

    MaterialParameters
    Material::parse_parameters(ParameterHandler &prm, const std::string &where)
    {
      MaterialParameters p;
      parse_preset_and_law(prm, where, p);
      parse_constants(prm, where, p);
      check_admissibility(p, where);
      return p;
    }

    double
    Material::energy(const Tensor<2, 3> &F,
                     const FibreFrame   &frame,
                     const double        gamma_f,
                     const double        active_tension) const
    {
      Mat3<double> Fm;
      for (unsigned int i = 0; i < 3; ++i)
        for (unsigned int j = 0; j < 3; ++j)
          Fm[i][j] = F[i][j];
      return energy_density(parameters, Fm, frame, gamma_f, active_tension);
    }

    Tensor<2, 3>
    Material::closed_form_stress(const Tensor<2, 3> &F,
                                 const bool          in_plane_only) const
    {
      // the derivative of the energy above in closed form for the two laws
      // whose stress is one line (the hot path of the FSI benchmarks; the
      // unit test material_derivatives checks it against the AD):
      // St Venant-Kirchhoff P = F (lambda tr(E) I + 2 a E), neo-Hookean
      // P = a J^{-2/3} (F - I1/3 F^{-T}), both + U'(J) J F^{-T}
      const double J = determinant(F);
      if (!(J > 0.0) || !std::isfinite(J))
        throw NonPhysicalDeformation("non-physical deformation: det F = " +
                                     std::to_string(J));
      const Tensor<2, 3> I = unit_symmetric_tensor<3>();
      Tensor<2, 3>       P;
      if (parameters.law == Law::st_venant_kirchhoff)
        {
          const Tensor<2, 3> E = 0.5 * (transpose(F) * F - I);
          P = F * (parameters.lambda * trace(E) * I + 2.0 * parameters.a * E);
        }
      const bool         neo_hookean = parameters.law == Law::neo_hookean;
      const Tensor<2, 3> F_inv_T     = neo_hookean || parameters.beta != 0.0
                                         ? transpose(invert(F))
                                         : Tensor<2, 3>();
      if (neo_hookean)
        P = parameters.a * std::pow(J, -2.0 / 3.0) *
            (F - scalar_product(F, F) / 3.0 * F_inv_T);
      if (parameters.beta != 0.0)
        P +=
          VolumetricEnergy::first_derivative(parameters.beta, J) * J * F_inv_T;
      if (!std::isfinite(P.norm()))
        throw NonPhysicalDeformation("non-finite stress");
      if (in_plane_only)
        for (unsigned int i = 0; i < 3; ++i)
          for (unsigned int j = 0; j < 3; ++j)
            if (i == 2 || j == 2)
              P[i][j] = 0.0;
      return P;
    }

    Tensor<2, 3>
    Material::stress(const Tensor<2, 3> &F,
                     const FibreFrame   &frame,
                     const double        gamma_f,
                     const double        active_tension,
                     const bool          in_plane_only) const
    {
      if ((parameters.law == Law::st_venant_kirchhoff ||
           parameters.law == Law::neo_hookean) &&
          gamma_f == 0.0 && active_tension == 0.0)
        return closed_form_stress(F, in_plane_only);
      if (in_plane_only)
        {
          Mat3<AD_plane> Fp;
          for (unsigned int i = 0; i < 3; ++i)
            for (unsigned int j = 0; j < 3; ++j)
              Fp[i][j] = i < 2 && j < 2 ? AD_plane(4, 2 * i + j, F[i][j])
                                        : AD_plane(F[i][j]);
          const AD_plane W =
            energy_density(parameters, Fp, frame, gamma_f, active_tension);
          Tensor<2, 3> P;
          for (unsigned int k = 0; k < 4; ++k)
            P[k / 2][k % 2] = W.dx(k);
          return P;
        }
      Mat3<AD1> Fm;
      for (unsigned int k = 0; k < 9; ++k)
        Fm[k / 3][k % 3] = AD1(9, k, F[k / 3][k % 3]);
      const AD1 W =
        energy_density(parameters, Fm, frame, gamma_f, active_tension);
      Tensor<2, 3> P;
      for (unsigned int k = 0; k < 9; ++k)
        P[k / 3][k % 3] = W.dx(k);
      return P;
    }

    void
    Material::stress_and_tangent(const Tensor<2, 3> &F,
                                 const FibreFrame   &frame,
                                 const double        gamma_f,
                                 const double        active_tension,
                                 Tensor<2, 3>       &P,
                                 Tensor<4, 3>       &A) const
    {
      Mat3<AD2> Fm;
      for (unsigned int k = 0; k < 9; ++k)
        Fm[k / 3][k % 3] = AD2(9, k, AD1(9, k, F[k / 3][k % 3]));
      const AD2 W =
        energy_density(parameters, Fm, frame, gamma_f, active_tension);
      for (unsigned int k = 0; k < 9; ++k)
        {
          P[k / 3][k % 3] = W.dx(k).val();
          for (unsigned int l = 0; l < 9; ++l)
            A[k / 3][k % 3][l / 3][l % 3] = W.dx(k).dx(l);
        }
    }
  } // namespace structure
} // namespace ifed
