#include <deal.II/base/timer.h>

#include <deal.II/lac/solver_cg.h>
#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/solver_gmres.h>
#include <deal.II/lac/trilinos_precondition.h>

#include <ifed/base/exceptions.h>
#include <ifed/structure/direct_solver.h>
#include <ifed/structure/mesh.h>
#include <ifed/structure/quasi_static_solver.h>

#include <limits>
#include <sstream>

#include <Epetra_MultiVector.h>
#include <Teuchos_ParameterList.hpp>

namespace ifed
{
  namespace structure
  {
    namespace
    {
      const double nan = std::numeric_limits<double>::quiet_NaN();

      /**
       * Right preconditioner of the mixed saddle-point system
       * [A B^T; B C] (displacement u, scaled pressure q): the block upper
       * triangle [A B^T; 0 S] with S = C - B A^-1 B^T approximated by
       * -Ŝ, Ŝ the weighted pressure mass matrix (solved by CG + Jacobi to
       * 1e-3), and A^-1 by one ML AMG V-cycle on the displacement block.
       * The system vectors hold the owned displacement entries, then the
       * owned pressure entries.
       */
      class BlockTriangularPreconditioner
      {
      public:
        BlockTriangularPreconditioner(
          const TrilinosWrappers::SparseMatrix    &system,
          const TrilinosWrappers::PreconditionAMG &amg,
          const TrilinosWrappers::SparseMatrix    &schur,
          const IndexSet                          &system_owned,
          const IndexSet                          &u_owned,
          const IndexSet                          &p_owned,
          const MPI_Comm                           comm)
            : system(system)
            , amg(amg)
            , schur(schur)
            , n_u(u_owned.n_elements())
            , x(system_owned, comm)
            , y(system_owned, comm)
            , ru(u_owned, comm)
            , zu(u_owned, comm)
            , rp(p_owned, comm)
            , zp(p_owned, comm)
        {
          jacobi.initialize(schur);
        }

        void
        vmult(TrilinosWrappers::MPI::Vector       &dst,
              const TrilinosWrappers::MPI::Vector &src) const
        {
          // z_q = -Ŝ^-1 r_q
          std::copy(src.begin() + n_u, src.end(), rp.begin());
          zp = 0;
          ReductionControl control(200, 1e-300, 1e-3, false, false);
          SolverCG<TrilinosWrappers::MPI::Vector> cg(control);
          cg.solve(schur, zp, rp, jacobi);
          zp *= -1.0;
          // z_u = A^-1 (r_u - B^T z_q)
          x = 0;
          std::copy(zp.begin(), zp.end(), x.begin() + n_u);
          system.vmult(y, x);
          std::copy(src.begin(), src.begin() + n_u, ru.begin());
          std::transform(ru.begin(),
                         ru.end(),
                         y.begin(),
                         ru.begin(),
                         [](const double a, const double b) { return a - b; });
          amg.vmult(zu, ru);
          std::copy(zu.begin(), zu.end(), dst.begin());
          std::copy(zp.begin(), zp.end(), dst.begin() + n_u);
        }

      private:
        const TrilinosWrappers::SparseMatrix    &system;
        const TrilinosWrappers::PreconditionAMG &amg;
        const TrilinosWrappers::SparseMatrix    &schur;
        TrilinosWrappers::PreconditionJacobi     jacobi;
        const std::size_t                        n_u;
        mutable TrilinosWrappers::MPI::Vector    x, y, ru, zu, rp, zp;
      };
    } // namespace

    template <int dim>
    double
    QuasiStaticSolver<dim>::prescribed_volume(const double load) const
    {
      // piecewise linear through (0, V0) and the volumes at the load levels
      const auto volume = [&](const unsigned int k) {
        if (k == 0)
          return reference_volume;
        const double V = parameters.cavity_volumes[k - 1];
        return parameters.cavity_volume_is_ratio ? V * reference_volume : V;
      };
      std::vector<double> levels = {0.0};
      if (parameters.cavity_volumes.size() == 1)
        levels.push_back(1.0);
      else
        levels.insert(levels.end(),
                      parameters.load_levels.begin(),
                      parameters.load_levels.end());
      unsigned int k = 1;
      while (k + 1 < levels.size() && load > levels[k])
        ++k;
      const double t = (load - levels[k - 1]) / (levels[k] - levels[k - 1]);
      return volume(k - 1) + t * (volume(k) - volume(k - 1));
    }

    template <int dim>
    unsigned int
    QuasiStaticSolver<dim>::solve_linear(
      const std::vector<const TrilinosWrappers::MPI::Vector *> &b,
      const std::vector<TrilinosWrappers::MPI::Vector *>       &x)
    {
      Timer timer;
      for (auto *xk : x)
        *xk = 0;
      unsigned int its = 0;
      if (parameters.linear_solver != "amg")
        {
          if (!direct_solver)
            direct_solver =
              std::make_unique<DirectSolver>(matrix.trilinos_matrix(),
                                             parameters.linear_solver ==
                                               "direct distributed",
                                             comm);
          // a singular matrix (e.g. a deformation past the limit point)
          // fails this Newton step like a linear solver that does not
          // converge, on every rank together
          bool solved = direct_solver->factorize();
          for (unsigned int k = 0; k < b.size() && solved; ++k)
            solved = direct_solver->solve(b[k]->trilinos_vector(),
                                          x[k]->trilinos_vector());
          if (!solved)
            throw SolverControl::NoConvergence(0, 0);
          its = 1;
        }
      else
        {
          TrilinosWrappers::PreconditionAMG::AdditionalData data;
          data.elliptic              = true;
          data.higher_order_elements = parameters.degree > 1;
          data.smoother_sweeps       = 2;
          data.aggregation_threshold = 1e-4;
          data.constant_modes        = constant_modes;
          Teuchos::ParameterList              list;
          std::unique_ptr<Epetra_MultiVector> translations;
          // the matrix AMG works on: the displacement block for mixed
          const TrilinosWrappers::SparseMatrix &amg_matrix =
            mixed ? displacement_matrix : matrix;
          data.set_parameters(list, translations, amg_matrix);
          list.set("null space: type", "pre-computed");
          list.set("null space: dimension", int(n_rigid_body_modes));
          list.set("null space: vectors", rigid_body_modes->Values());
          TrilinosWrappers::PreconditionAMG amg;
          amg.initialize(amg_matrix, list);

          std::unique_ptr<BlockTriangularPreconditioner> prec;
          if (mixed)
            prec =
              std::make_unique<BlockTriangularPreconditioner>(matrix,
                                                              amg,
                                                              schur_matrix,
                                                              system_owned,
                                                              part.owned,
                                                              pressure_owned,
                                                              comm);
          for (unsigned int k = 0; k < b.size(); ++k)
            {
              SolverControl control(parameters.max_linear,
                                    parameters.linear_tolerance *
                                      b[k]->l2_norm());
              if (mixed)
                {
                  SolverFGMRES<TrilinosWrappers::MPI::Vector> fgmres(
                    control,
                    SolverFGMRES<TrilinosWrappers::MPI::Vector>::AdditionalData(
                      200));
                  fgmres.solve(matrix, *x[k], *b[k], *prec);
                }
              else
                {
                  SolverGMRES<TrilinosWrappers::MPI::Vector> gmres(
                    control,
                    SolverGMRES<TrilinosWrappers::MPI::Vector>::AdditionalData(
                      200));
                  gmres.solve(matrix, *x[k], *b[k], amg);
                }
              its += control.last_step();
            }
        }
      for (auto *xk : x)
        constraints.distribute(*xk);
      solve_seconds += timer.wall_time();
      return its;
    }

    template <int dim>
    bool
    QuasiStaticSolver<dim>::newton(const double load, StepStats &stats)
    {
      const double tolerance =
        parameters.residual_tolerance * reference_residual;
      TrilinosWrappers::MPI::Vector u(system_owned, comm),
        du(system_owned, comm), trial(system_owned, comm), w;
      if (volume_control)
        w.reinit(system_owned, comm);
      pack_state(u);
      double P = cavity_pressure;
      double r = residual_norm(u, load, P);
      newton_failure =
        "Newton did not converge in Maximum Newton iterations = " +
        std::to_string(parameters.max_newton);
      for (unsigned int it = 0; it < parameters.max_newton; ++it)
        {
          if (!std::isfinite(r))
            {
              newton_failure = "the deformation became non-physical (det F <= "
                               "0 at a quadrature point)";
              return false;
            }
          if (r <= tolerance)
            {
              stats.residual = r;
              return true;
            }
          if (!assemble_newton_system(u, load, P))
            return false;
          double dP = 0;
          if (!solve_newton_step(du, w, dP, stats))
            return false;
          ++stats.newton_iterations;

          // Line search on the directional derivative of the energy,
          // s(alpha) = du . R(u + alpha du) (s(0) = -du . K du < 0): accept
          // alpha once |s(alpha)| <= 0.8 |s(0)|. The residual norm is a poor
          // merit function for slender bodies: the first step of a bending
          // beam raises large self-equilibrated axial forces that the next
          // step removes.
          // Under volume control s is the derivative of the Lagrangian
          // Pi - P (V - V*) along (du, dP), whose stationary point is sought
          // the same way; a step that lowers the residual norm is taken too.
          const double s0    = -(du * rhs) - dP * volume_residual;
          double       alpha = 1.0, r_trial = r;
          bool         accepted = false;
          for (unsigned int ls = 0; ls < (parameters.line_search ? 8 : 1); ++ls)
            {
              trial = u;
              trial.add(alpha, du);
              r_trial = residual_norm(trial, load, P + alpha * dP);
              const double s_alpha =
                std::isfinite(r_trial)
                  ? -(du * rhs) - dP * volume_residual
                  : std::numeric_limits<double>::infinity();
              if (parameters.verbose)
                log << "      ls alpha " << alpha << " s0 " << s0 << " s "
                    << s_alpha << " r_trial " << r_trial << "\n";
              if (std::isfinite(r_trial) &&
                  (!parameters.line_search ||
                   std::abs(s_alpha) <= 0.8 * std::abs(s0) ||
                   (volume_control && r_trial < r)))
                {
                  accepted = true;
                  break;
                }
              alpha *= 0.5;
            }
          if (!accepted)
            {
              newton_failure = std::isfinite(r_trial)
                                 ? "the line search found no acceptable step"
                                 : "every trial step of the line search made "
                                   "the deformation non-physical (det F <= 0)";
              return false;
            }
          u = trial;
          r = r_trial;
          P += alpha * dP;
          cavity_pressure = P;
          // Round-off floor: with a large Beta the residual cannot fall much
          // below eps * Beta * |grad u| relative to a small load, so a step
          // that moves the solution by less than the displacement tolerance
          // (relative to |u|) also ends the iteration.
          const double du_norm = alpha * du.l2_norm();
          if (alpha == 1.0 &&
              du_norm <= parameters.displacement_tolerance * u.l2_norm())
            {
              unpack_state(u, solution, pressure);
              stats.residual = r;
              return true;
            }
          if (parameters.verbose)
            log << "    newton " << it << " alpha " << alpha << " residual "
                << r / reference_residual << "\n";
          unpack_state(u, solution, pressure);
        }
      stats.residual = r;
      return r <= tolerance;
    }

    template <int dim>
    bool
    QuasiStaticSolver<dim>::assemble_newton_system(
      const TrilinosWrappers::MPI::Vector &u,
      const double                         load,
      const double                         P)
    {
      TrilinosWrappers::MPI::Vector ug, pg;
      unpack_state(u, ug, pg);
      int failed = 0;
      try
        {
          assemble(ug, pg, load, P, true);
        }
      catch (const NonPhysicalDeformation &)
        {
          failed = 1;
        }
      if (Utilities::MPI::max(failed, comm) > 0)
        {
          newton_failure = "the deformation became non-physical (det F "
                           "<= 0 at a quadrature point)";
          return false;
        }
      return true;
    }

    template <int dim>
    bool
    QuasiStaticSolver<dim>::solve_newton_step(TrilinosWrappers::MPI::Vector &du,
                                              TrilinosWrappers::MPI::Vector &w,
                                              double                        &dP,
                                              StepStats &stats)
    {
      // Volume control: the bordered system [K -g; g^T 0] [du; dP] =
      // [b; -(V - V*)] by its Schur complement on the scalar: K a = b,
      // K w = g, dP = -(V - V* + g.a) / (g.w), du = a + dP w.
      try
        {
          const unsigned int its =
            volume_control ? solve_linear({&rhs, &cavity_gradient}, {&du, &w})
                           : solve_linear({&rhs}, {&du});
          stats.linear_iterations += its;
          max_linear_newton = std::max(max_linear_newton, its);
          if (volume_control)
            {
              const double gw = cavity_gradient * w;
              if (!(std::abs(gw) > 0) || !std::isfinite(gw))
                throw SolverControl::NoConvergence(0, 0);
              dP = -(volume_residual + cavity_gradient * du) / gw;
              du.add(dP, w);
            }
        }
      catch (const SolverControl::NoConvergence &)
        {
          log << "    linear solver did not converge\n";
          newton_failure = "the linear solver did not converge";
          return false;
        }
      return true;
    }

    template <int dim>
    std::string
    QuasiStaticSolver<dim>::failure_message(const double from, const double to)
    {
      run_failed        = true;
      failed_load       = to;
      last_converged    = current_result(from);
      last_min_jacobian = part.deformed_measure(solution).min_J;
      // the load-displacement slope d(load)/d|u| of the last converged step
      // against the first one: near a limit point it falls to zero
      load_slope_ratio = nan;
      if (load_path.size() >= 3)
        {
          const auto  &p = load_path;
          const size_t n = p.size() - 1;
          const double first =
            (p[1].first - p[0].first) / (p[1].second - p[0].second);
          const double last =
            (p[n].first - p[n - 1].first) / (p[n].second - p[n - 1].second);
          load_slope_ratio = last / first;
        }
      const bool linear_failed =
        newton_failure == "the linear solver did not converge";
      limit_suspected = !volume_control && load_slope_ratio < 0.1 &&
                        last_min_jacobian > 0 && !linear_failed;

      std::ostringstream m;
      m << "Structure/Nonlinear solver: Newton failed at load factor " << to
        << " (from " << from
        << ") and the load step would fall below Minimum load step = "
        << parameters.minimum_load_step << ": " << newton_failure << ".";
      if (limit_suspected)
        m << " Every element is valid at load " << from
          << " (min det F = " << last_min_jacobian
          << ") and the load-displacement slope d(load)/d|u| fell to "
          << load_slope_ratio
          << " of its initial value: the load likely exceeds the structure's "
             "limit load, past which no "
             "equilibrium exists under pressure control. Volume control passes "
             "it: prescribe the cavity volume "
             "(Structure/Boundary conditions/Cavity volume, with "
             "Measurements/Cavity boundary id and Cavity base "
             "z) and let the pressure follow.";
      // remedies that differ from the scene's settings
      std::vector<std::string> remedies;
      remedies.push_back(volume_control
                           ? "lower Structure/Boundary conditions/Cavity volume"
                           : "lower the load");
      remedies.push_back("refine the mesh");
      if (parameters.degree == 2 && !mixed && !parameters.mean_dilatation)
        remedies.push_back("set Structure/Volumetric formulation = mixed (or "
                           "mean dilatation) for a large Beta");
      if (parameters.degree == 1 && !parameters.mean_dilatation)
        remedies.push_back("set Structure/Volumetric formulation = mean "
                           "dilatation (P1 locks at a large Beta)");
      if (!mixed && !limit_suspected)
        remedies.push_back("lower Beta");
      if (linear_failed && parameters.linear_solver == "amg")
        remedies.push_back(
          "set Structure/Nonlinear solver/Linear solver = direct");
      if (!limit_suspected && parameters.minimum_load_step > 1e-6)
        remedies.push_back(
          "lower Structure/Nonlinear solver/Minimum load step");
      m << (limit_suspected ? " Otherwise: " : " Remedies: ");
      for (unsigned int i = 0; i < remedies.size(); ++i)
        m << (i > 0 ? (i + 1 == remedies.size() ? " or " : ", ") : "")
          << remedies[i];
      m << ". Results up to load " << from << " are in the output directory.";
      return m.str();
    }

#define IFED_INSTANTIATE(dim)                                                  \
  template double QuasiStaticSolver<dim>::prescribed_volume(const double load) \
    const;                                                                     \
  template unsigned int QuasiStaticSolver<dim>::solve_linear(                  \
    const std::vector<const TrilinosWrappers::MPI::Vector *> &b,               \
    const std::vector<TrilinosWrappers::MPI::Vector *>       &x);                    \
  template bool QuasiStaticSolver<dim>::newton(const double load,              \
                                               StepStats   &stats);              \
  template bool QuasiStaticSolver<dim>::assemble_newton_system(                \
    const TrilinosWrappers::MPI::Vector &u,                                    \
    const double                         load,                                 \
    const double                         P);                                                           \
  template bool QuasiStaticSolver<dim>::solve_newton_step(                     \
    TrilinosWrappers::MPI::Vector &du,                                         \
    TrilinosWrappers::MPI::Vector &w,                                          \
    double                        &dP,                                         \
    StepStats                     &stats);                                                         \
  template std::string QuasiStaticSolver<dim>::failure_message(                \
    const double from, const double to);

    IFED_INSTANTIATE(2)
    IFED_INSTANTIATE(3)
#undef IFED_INSTANTIATE
  } // namespace structure
} // namespace ifed
