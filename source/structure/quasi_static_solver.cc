// ifed-heart: quasi-static Newton-Krylov solver.
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/timer.h>

#include <deal.II/lac/solver_cg.h>
#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/solver_gmres.h>
#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/lac/trilinos_solver.h>
#include <deal.II/lac/trilinos_sparsity_pattern.h>

#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_fe.h>
#include <deal.II/fe/mapping_fe_field.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/tria_description.h>
#include <deal.II/numerics/data_out.h>
#include <deal.II/numerics/vector_tools.h>

#include <ifed/base/binary_io.h>
#include <ifed/base/exceptions.h>
#include <ifed/base/units.h>
#include <ifed/structure/activation.h>
#include <ifed/structure/direct_solver.h>
#include <ifed/structure/mesh.h>
#include <ifed/structure/quasi_static_solver.h>
#include <ifed/structure/thick_cylinder.h>
#include <ifed/structure/thick_sphere.h>

#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>

#include <Epetra_CrsMatrix.h>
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
    QuasiStaticSolver<dim>::QuasiStaticSolver(
      const StructureParameters &parameters,
      const MPI_Comm             comm,
      ConditionalOStream        &log)
        : parameters(parameters)
        , comm(comm)
        , log(log)
        , part(this->parameters, comm)
        , output(part, this->parameters.output_directory)
    {
    }

    template <int dim>
    QuasiStaticSolver<dim>::~QuasiStaticSolver()
    {
      pressure_dof_handler.clear();
    }

    template <int dim>
    void
    QuasiStaticSolver<dim>::setup()
    {
      Timer timer;
      {
        Triangulation<dim> serial;
        build_serial_mesh(parameters,
                          parameters.output_directory,
                          comm,
                          serial);
        check_mesh_against_parameters(serial,
                                      parameters,
                                      parameters.mesh_file.empty()
                                        ? parameters.mesh_source
                                        : parameters.mesh_file);
        part.setup(serial);
      }
      system_owned    = part.owned;
      system_relevant = part.relevant;
      mixed           = parameters.mixed_pressure;
      if (mixed)
        {
          pressure_fe = std::make_unique<FE_SimplexP<dim>>(1);
          pressure_dof_handler.reinit(part.tria);
          pressure_dof_handler.distribute_dofs(*pressure_fe);
          pressure_owned = pressure_dof_handler.locally_owned_dofs();
          DoFTools::extract_locally_relevant_dofs(pressure_dof_handler,
                                                  pressure_relevant);
          const types::global_dof_index n_u = part.dof_handler.n_dofs();
          const types::global_dof_index n_p = pressure_dof_handler.n_dofs();
          system_owned                      = IndexSet(n_u + n_p);
          system_owned.add_indices(part.owned);
          system_owned.add_indices(pressure_owned, n_u);
          system_relevant = IndexSet(n_u + n_p);
          system_relevant.add_indices(part.relevant);
          system_relevant.add_indices(pressure_relevant, n_u);
          // The Newton unknown is q = p / pressure_scale with pressure_scale
          // = mu / h (mu: the smallest shear modulus, h: the mean cell size),
          // so that q is a length like u and the pressure rows of the
          // residual are forces like the displacement rows: norms, the line
          // search and the Krylov tolerance then weigh both blocks alike.
          double volume = 0;
          for (const auto &cell : part.tria.active_cell_iterators())
            if (cell->is_locally_owned())
              {
                Tensor<2, dim> M;
                for (unsigned int k = 0; k < dim; ++k)
                  for (unsigned int d = 0; d < dim; ++d)
                    M[k][d] = cell->vertex(k + 1)[d] - cell->vertex(0)[d];
                volume += std::abs(determinant(M)) / (dim == 3 ? 6.0 : 2.0);
              }
          volume    = Utilities::MPI::sum(volume, comm);
          double mu = std::numeric_limits<double>::max();
          for (const auto &m : parameters.materials)
            mu = std::min(mu, m.second.shear_modulus());
          const double h =
            dim == 3
              ? std::cbrt(volume / double(part.tria.n_global_active_cells()))
              : std::sqrt(volume / double(part.tria.n_global_active_cells()));
          pressure_scale = mu / h;
        }

      setup_system();
      {
        auto e  = std::make_unique<ElasticForce<dim>>(part,
                                                     parameters.active_tension,
                                                     parameters.mean_dilatation,
                                                     mixed);
        elastic = e.get();
        forces.add(std::move(e));
      }
      if (!parameters.pressure.empty())
        forces.add(
          std::make_unique<FollowerPressure<dim>>(part, parameters.pressure));
      volume_control = !parameters.cavity_volumes.empty();
      if (volume_control)
        {
          cavity_force = std::make_unique<FollowerPressure<dim>>(
            part,
            std::map<unsigned int, double>{
              {static_cast<unsigned int>(parameters.cavity_id), 1.0}});
          cavity_gradient.reinit(system_owned, comm);
        }
      if (!parameters.springs.empty())
        forces.add(
          std::make_unique<NormalSprings<dim>>(part, parameters.springs));
      if (!parameters.tethers.empty())
        forces.add(std::make_unique<Tether<dim>>(part,
                                                 parameters.tethers,
                                                 Tensor<1, dim>()));

      if constexpr (dim == 3)
        if (!parameters.fibre_file.empty())
          part.fibres.write_csv(parameters.output_directory + "/" +
                                  parameters.fibre_file,
                                part.dof_handler,
                                comm);

      if (parameters.active_strain_time >= 0)
        log << "Active strain at t = " << parameters.active_strain_time
            << " s\n";

      // The reference residual: the full external load at u = 0.
      solution = 0;
      if (mixed)
        pressure = 0;
      TrilinosWrappers::MPI::Vector zero(system_owned, comm);
      if (volume_control)
        {
          reference_volume = cavity_volume();
          require(reference_volume > 0,
                  "Structure/Boundary conditions/Cavity volume: the unloaded "
                  "cavity (Measurements/Cavity boundary "
                  "id = " +
                    std::to_string(parameters.cavity_id) +
                    ", Cavity base z) encloses " +
                    std::to_string(reference_volume / units::mL) +
                    " mL: it is not a closed cavity (check the boundary id and "
                    "the base plane)");
        }
      reference_residual = residual_norm(zero, 1.0, 0.0);
      if (volume_control)
        {
          // the force a cavity pressure of the smallest shear modulus exerts,
          // and a volume error of V0 weighed like it
          double mu = std::numeric_limits<double>::max();
          for (const auto &m : parameters.materials)
            mu = std::min(mu, m.second.shear_modulus());
          reference_residual =
            std::max(reference_residual, mu * cavity_gradient.l2_norm());
          volume_weight = reference_residual / reference_volume;
        }
      if (!(reference_residual > 0))
        reference_residual = 1.0;
      setup_seconds = timer.wall_time();

      log << "Structure: " << part.tria.n_global_active_cells()
          << (dim == 3 ? " tetrahedra, P" : " triangles (plane strain), P")
          << parameters.degree << ", " << part.dof_handler.n_dofs()
          << " DoFs on " << Utilities::MPI::n_mpi_processes(comm)
          << " rank(s), "
          << QGaussSimplex<dim>(parameters.quadrature_points).size()
          << " quadrature points per cell"
          << (mixed ? ", mixed Taylor-Hood P2-P1 with " +
                        std::to_string(pressure_dof_handler.n_dofs()) +
                        " pressure DoFs"
                    : std::string())
          << (parameters.degree == 2 && parameters.curved_geometry &&
                  (parameters.mesh_source == "lv_ellipsoid" ||
                   parameters.mesh_source == "lv_layered")
                ? ", curved P2 geometry"
                : "")
          << "\n";

      step_series = CsvSeries(parameters.output_directory + "/load_steps.csv",
                              {"step",
                               "load",
                               "newton_iterations",
                               "linear_iterations",
                               "residual",
                               "wall_seconds"});
      probes      = std::make_unique<MeshProbes<dim>>(part, parameters.probes);
      std::vector<std::string> cols = {"load",
                                       "cavity_volume_ml",
                                       "cavity_pressure_kpa"};
      for (const auto &p : parameters.probes)
        for (const char *c : {"_x_mm", "_y_mm", "_z_mm"})
          cols.push_back(p.name + c);
      level_series =
        CsvSeries(parameters.output_directory + "/load_levels.csv", cols);
    }

    template <int dim>
    void
    QuasiStaticSolver<dim>::setup_system()
    {
      constraints.clear();
      constraints.reinit(system_relevant);
      for (const auto &d : parameters.dirichlet)
        {
          require(dim == 3 || !d.second[2],
                  "Structure/Boundary conditions/Dirichlet: a 2D structure has "
                  "no z component");
          const ComponentMask mask(
            std::vector<bool>(d.second.begin(), d.second.begin() + dim));
          VectorTools::interpolate_boundary_values(*part.mapping,
                                                   part.dof_handler,
                                                   d.first,
                                                   Functions::ZeroFunction<dim>(
                                                     dim),
                                                   constraints,
                                                   mask);
        }
      constraints.close();
      const unsigned int rank = Utilities::MPI::this_mpi_process(comm);
      const bool         amg  = parameters.linear_solver == "amg";
      // a matrix on one DoFHandler with the sparsity of its cells' couplings
      const auto reinit_matrix =
        [&](TrilinosWrappers::SparseMatrix  &A,
            const DoFHandler<dim>           &dh,
            const IndexSet                  &dh_owned,
            const IndexSet                  &dh_relevant,
            const AffineConstraints<double> &dh_constraints) {
          TrilinosWrappers::SparsityPattern sp(dh_owned,
                                               dh_owned,
                                               dh_relevant,
                                               comm);
          DoFTools::make_sparsity_pattern(dh, sp, dh_constraints, false, rank);
          sp.compress();
          A.reinit(sp);
        };
      if (!mixed || amg)
        reinit_matrix(mixed ? displacement_matrix : matrix,
                      part.dof_handler,
                      part.owned,
                      part.relevant,
                      constraints);
      if (mixed)
        {
          // the whole saddle-point matrix [K_uu K_uq; K_qu K_qq]
          TrilinosWrappers::SparsityPattern    sp(system_owned,
                                               system_owned,
                                               system_relevant,
                                               comm);
          std::vector<types::global_dof_index> ind(part.fe->n_dofs_per_cell()),
            pind(pressure_fe->n_dofs_per_cell()), all(ind.size() + pind.size());
          for (const auto &cell : part.dof_handler.active_cell_iterators())
            if (cell->is_locally_owned())
              {
                cell->get_dof_indices(ind);
                pressure_cell(cell)->get_dof_indices(pind);
                system_dof_indices(ind, pind, all);
                constraints.add_entries_local_to_global(all, sp, false);
              }
          sp.compress();
          matrix.reinit(sp);
          if (amg)
            reinit_matrix(schur_matrix,
                          pressure_dof_handler,
                          pressure_owned,
                          pressure_relevant,
                          AffineConstraints<double>());
          pressure.reinit(pressure_owned, pressure_relevant, comm);
        }
      rhs.reinit(system_owned, comm);
      solution.reinit(part.owned, part.relevant, comm);
      if (mixed && !amg)
        return; // the rigid-body modes are for AMG on the displacement block

      // Near-null space of elasticity for ML, built once from the reference
      // geometry: dim translations and the rotations (3 in 3D, 1 in 2D).
      DoFTools::extract_constant_modes(part.dof_handler,
                                       ComponentMask(dim, true),
                                       constant_modes);
      rigid_body_modes = std::make_unique<Epetra_MultiVector>(
        (mixed ? displacement_matrix : matrix).trilinos_matrix().DomainMap(),
        n_rigid_body_modes);
      Epetra_MultiVector   &rbm = *rigid_body_modes;
      const Quadrature<dim> support(part.fe->get_unit_support_points());
      FEValues<dim>         fev(*part.mapping,
                        *part.fe,
                        support,
                        update_quadrature_points);
      std::vector<types::global_dof_index> ind(part.fe->n_dofs_per_cell());
      for (const auto &cell : part.dof_handler.active_cell_iterators())
        if (cell->is_locally_owned())
          {
            fev.reinit(cell);
            cell->get_dof_indices(ind);
            for (unsigned int i = 0; i < part.fe->n_dofs_per_cell(); ++i)
              if (part.owned.is_element(ind[i]))
                {
                  const unsigned int l = part.owned.index_within_set(ind[i]);
                  const unsigned int c =
                    part.fe->system_to_component_index(i).first;
                  const Point<dim> &x = fev.quadrature_point(i);
                  for (unsigned int m = 0; m < n_rigid_body_modes; ++m)
                    rbm[m][l] = 0;
                  rbm[c][l] = 1;
                  if (dim == 2)
                    // the rotation (-y, x)
                    rbm[2][l] = c == 0 ? -x[1] : x[0];
                  else
                    {
                      // rotation about e_k, up to sign: (e_k x x)_c
                      const unsigned int c1 = (c + 1) % 3, c2 = (c + 2) % 3;
                      rbm[3 + c2][l] = x[c1];
                      rbm[3 + c1][l] = -x[c2];
                    }
                }
          }
    }

    template <int dim>
    void
    QuasiStaticSolver<dim>::assemble(
      const TrilinosWrappers::MPI::Vector &u,
      const TrilinosWrappers::MPI::Vector &p_field,
      const double                         load,
      const double                         cavity_p,
      const bool                           with_matrix)
    {
      Timer      timer;
      const bool amg_blocks =
        mixed && with_matrix && parameters.linear_solver == "amg";
      if (with_matrix)
        matrix = 0;
      if (amg_blocks)
        {
          displacement_matrix = 0;
          schur_matrix        = 0;
        }
      rhs = 0;
      if (volume_control)
        cavity_gradient = 0;

      const unsigned int n = part.fe->n_dofs_per_cell();
      // mixed: m pressure DoFs per cell after the n displacement DoFs of
      // the local system
      const unsigned int m = mixed ? pressure_fe->n_dofs_per_cell() : 0;
      FullMatrix<double> K(n + m, n + m), K_uu(n, n), S(m, m);
      FullMatrix<double> K_cavity(volume_control ? n : 0,
                                  volume_control ? n : 0);
      Vector<double> r(n + m), r_u(n), g_cell(volume_control ? n : 0);
      std::vector<types::global_dof_index> ind(n), pind(m), all(n + m);
      std::vector<double>                  p_local(m);
      CellState<dim>                       state;
      state.displacement.reinit(n);
      state.load = load;
      // A cell with det F <= 0 ends this rank's loop; every rank still takes
      // part in the compress() calls below, then all throw together.
      int         failed = 0;
      std::string failure;
      try
        {
          for (const auto &cell : part.dof_handler.active_cell_iterators())
            if (cell->is_locally_owned())
              {
                // the displacement terms: the part's force contributions
                state.cell = cell;
                cell->get_dof_values(u, state.displacement);
                K_uu = 0;
                r_u  = 0;
                forces.add_cell(state, r_u, with_matrix ? &K_uu : nullptr);
                cell->get_dof_indices(ind);
                if (volume_control)
                  {
                    // the cavity's load g at unit pressure (= dV/du), scaled by
                    // cavity_p
                    g_cell     = 0;
                    K_cavity   = 0;
                    state.load = 1.0;
                    cavity_force->add_cell(state,
                                           g_cell,
                                           with_matrix ? &K_cavity : nullptr);
                    state.load = load;
                    r_u.add(cavity_p, g_cell);
                    if (with_matrix)
                      K_uu.add(cavity_p, K_cavity);
                    constraints.distribute_local_to_global(g_cell,
                                                           ind,
                                                           cavity_gradient);
                  }
                K = 0;
                r = 0;
                for (unsigned int i = 0; i < n; ++i)
                  {
                    r(i) = r_u(i);
                    if (with_matrix)
                      for (unsigned int j = 0; j < n; ++j)
                        K(i, j) = K_uu(i, j);
                  }
                if (mixed)
                  {
                    pressure_cell(cell)->get_dof_indices(pind);
                    for (unsigned int k = 0; k < m; ++k)
                      p_local[k] = p_field(pind[k]);
                    if (amg_blocks)
                      S = 0;
                    add_mixed_terms(cell,
                                    state.displacement,
                                    p_local,
                                    with_matrix,
                                    amg_blocks,
                                    r,
                                    K,
                                    S);
                  }
                system_dof_indices(ind, pind, all);
                if (with_matrix)
                  constraints.distribute_local_to_global(
                    K, r, all, matrix, rhs);
                else
                  constraints.distribute_local_to_global(r, all, rhs);
                if (amg_blocks)
                  {
                    for (unsigned int i = 0; i < n; ++i)
                      for (unsigned int j = 0; j < n; ++j)
                        K_uu(i, j) = K(i, j);
                    constraints.distribute_local_to_global(K_uu,
                                                           ind,
                                                           displacement_matrix);
                    schur_matrix.add(pind, S);
                  }
              }
        }
      catch (const NonPhysicalDeformation &e)
        {
          failed  = 1;
          failure = e.what();
        }
      if (with_matrix)
        matrix.compress(VectorOperation::add);
      if (amg_blocks)
        {
          displacement_matrix.compress(VectorOperation::add);
          schur_matrix.compress(VectorOperation::add);
        }
      rhs.compress(VectorOperation::add);
      if (volume_control)
        cavity_gradient.compress(VectorOperation::add);
      if (Utilities::MPI::max(failed, comm) > 0)
        throw NonPhysicalDeformation(failed ? failure
                                            : "det F <= 0 on another rank");
      if (with_matrix)
        {
          assembly_seconds += timer.wall_time();
          ++n_assemblies;
        }
    }

    template <int dim>
    void
    QuasiStaticSolver<dim>::add_mixed_terms(
      const typename DoFHandler<dim>::active_cell_iterator &cell,
      const Vector<double>                                 &u_local,
      const std::vector<double>                            &p_local,
      const bool                                            with_matrix,
      const bool                                            amg_blocks,
      Vector<double>                                       &r,
      FullMatrix<double>                                   &K,
      FullMatrix<double>                                   &S)
    {
      // Pi = int W_iso + p J - Beta (exp(p/Beta) - 1): the internal forces
      // p J F^-T : grad N_i and, scaled by c, the volume constraint
      // J - exp(p/Beta) = 0 tested with M_k; the unknown is q = p / c.
      const unsigned int               n    = part.fe->n_dofs_per_cell();
      const unsigned int               m    = p_local.size();
      const std::vector<unsigned int> &comp = part.component;
      const Quadrature<dim>           &quad = part.quadrature();
      if (!mixed_fev)
        mixed_fev = std::make_unique<FEValues<dim>>(
          *part.mapping, *part.fe, quad, update_gradients | update_JxW_values);
      FEValues<dim> &fev = *mixed_fev;
      fev.reinit(cell);
      const MaterialParameters &mp =
        part.material(cell->material_id()).get_parameters();
      const double                c = pressure_scale;
      std::vector<Tensor<1, dim>> dN(n);
      std::vector<double>         g_q(n);
      for (unsigned int q = 0; q < quad.size(); ++q)
        {
          const Tensor<2, dim> F =
            unit_symmetric_tensor<dim>() + cell_gradient(fev, comp, u_local, q);
          const double JxW = fev.JxW(q);
          for (unsigned int i = 0; i < n; ++i)
            dN[i] = fev.shape_grad_component(i, q, comp[i]);
          const double         J     = determinant(F);
          const Tensor<2, dim> FinvT = transpose(invert(F));
          for (unsigned int i = 0; i < n; ++i)
            g_q[i] = J * (FinvT[comp[i]] * dN[i]);
          // P1 pressure shape functions (affine in the unit cell)
          std::vector<double> M(m);
          for (unsigned int k = 0; k < m; ++k)
            M[k] = pressure_fe->shape_value(k, quad.point(q));
          double p_q = 0;
          for (unsigned int k = 0; k < m; ++k)
            p_q += p_local[k] * M[k];
          const double e = std::exp(p_q / mp.beta);
          for (unsigned int i = 0; i < n; ++i)
            r(i) -= p_q * g_q[i] * JxW;
          for (unsigned int k = 0; k < m; ++k)
            r(n + k) -= c * (J - e) * M[k] * JxW;
          if (!with_matrix)
            continue;
          add_cofactor_derivative(K, p_q, J, FinvT, dN, comp, JxW);
          for (unsigned int i = 0; i < n; ++i)
            for (unsigned int k = 0; k < m; ++k)
              {
                const double b = c * g_q[i] * M[k] * JxW;
                K(i, n + k) += b;
                K(n + k, i) += b;
              }
          // Schur complement model: -c^2 int (exp(p/Beta)/Beta + 1/mu_t)
          // M_k M_l (K_qq plus the displacement block's B A^-1 B^T ~ M /
          // mu_t), mu_t the shear modulus of the isochoric tangent A: for
          // isotropic A = lambda I x I + 2 mu II, mu = (3 A_abab - A_aabb) /
          // 30; it follows the stiffening of the law under load (62 -> 56
          // iterations per Newton step on problem 2, h = 4). At least a
          // tenth of the small-strain one.
          const Tensor<4, 3> &A  = elastic->cell_tangents()[q];
          double              s1 = 0, s2 = 0;
          for (unsigned int a1 = 0; a1 < 3; ++a1)
            for (unsigned int b1 = 0; b1 < 3; ++b1)
              {
                s1 += A[a1][b1][a1][b1];
                s2 += A[a1][a1][b1][b1];
              }
          const double mu_t =
            std::max((3 * s1 - s2) / 30.0, 0.1 * mp.shear_modulus());
          const double wS = c * c * (e / mp.beta + 1.0 / mu_t);
          for (unsigned int k = 0; k < m; ++k)
            for (unsigned int l = 0; l < m; ++l)
              {
                K(n + k, n + l) -= c * c * e / mp.beta * M[k] * M[l] * JxW;
                if (amg_blocks)
                  S(k, l) += wS * M[k] * M[l] * JxW;
              }
        }
    }

    template <int dim>
    void
    QuasiStaticSolver<dim>::system_dof_indices(
      const std::vector<types::global_dof_index> &ind,
      const std::vector<types::global_dof_index> &pind,
      std::vector<types::global_dof_index>       &all) const
    {
      std::copy(ind.begin(), ind.end(), all.begin());
      for (unsigned int k = 0; k < pind.size(); ++k)
        all[ind.size() + k] = pind[k] + part.dof_handler.n_dofs();
    }

    template <int dim>
    void
    QuasiStaticSolver<dim>::pack_state(TrilinosWrappers::MPI::Vector &x) const
    {
      x.reinit(system_owned, comm);
      TrilinosWrappers::MPI::Vector u(part.owned, comm);
      u = solution;
      std::copy(u.begin(), u.end(), x.begin());
      if (mixed)
        {
          TrilinosWrappers::MPI::Vector p(pressure_owned, comm);
          p = pressure;
          // system_owned's local elements: the owned displacement DoFs, then
          // the owned pressure DoFs (ascending global indices)
          auto xp = x.begin() + part.owned.n_elements();
          for (auto it = p.begin(); it != p.end(); ++it, ++xp)
            *xp = *it / pressure_scale;
        }
    }

    template <int dim>
    void
    QuasiStaticSolver<dim>::unpack_state(
      const TrilinosWrappers::MPI::Vector &x,
      TrilinosWrappers::MPI::Vector       &u_ghosted,
      TrilinosWrappers::MPI::Vector       &p_ghosted) const
    {
      TrilinosWrappers::MPI::Vector u(part.owned, comm);
      std::copy(x.begin(), x.begin() + part.owned.n_elements(), u.begin());
      u_ghosted.reinit(part.owned, part.relevant, comm);
      u_ghosted = u;
      if (mixed)
        {
          TrilinosWrappers::MPI::Vector p(pressure_owned, comm);
          auto xp = x.begin() + part.owned.n_elements();
          for (auto it = p.begin(); it != p.end(); ++it, ++xp)
            *it = *xp * pressure_scale;
          p_ghosted.reinit(pressure_owned, pressure_relevant, comm);
          p_ghosted = p;
        }
    }

    template <int dim>
    double
    QuasiStaticSolver<dim>::residual_norm(
      const TrilinosWrappers::MPI::Vector &x_owned,
      const double                         load,
      const double                         cavity_p)
    {
      TrilinosWrappers::MPI::Vector u, p;
      unpack_state(x_owned, u, p);
      int failed = 0;
      try
        {
          assemble(u, p, load, cavity_p, false);
        }
      catch (const NonPhysicalDeformation &)
        {
          failed = 1;
        }
      // Every rank must agree on the outcome.
      if (Utilities::MPI::max(failed, comm) > 0)
        return std::numeric_limits<double>::infinity();
      if (!volume_control)
        return rhs.l2_norm();
      volume_residual = cavity_volume(u) - prescribed_volume(load);
      return std::sqrt(rhs.norm_sqr() +
                       std::pow(volume_weight * volume_residual, 2));
    }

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
          }
          // Volume control: the bordered system [K -g; g^T 0] [du; dP] =
          // [b; -(V - V*)] by its Schur complement on the scalar: K a = b,
          // K w = g, dP = -(V - V* + g.a) / (g.w), du = a + dP w.
          double dP = 0;
          try
            {
              const unsigned int its =
                volume_control
                  ? solve_linear({&rhs, &cavity_gradient}, {&du, &w})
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
    double
    QuasiStaticSolver<dim>::cavity_volume(
      const TrilinosWrappers::MPI::Vector &u) const
    {
      if (parameters.cavity_id < 0)
        return nan;
      const QGaussSimplex<dim - 1> face_quad(parameters.quadrature_points + 1);
      FEFaceValues<dim>            ffv(*part.mapping,
                            *part.fe,
                            face_quad,
                            update_values | update_gradients |
                              update_normal_vectors | update_JxW_values |
                              update_quadrature_points);
      const FEValuesExtractors::Vector disp(0);
      std::vector<Tensor<2, dim>>      g(face_quad.size());
      std::vector<Tensor<1, dim>>      v(face_quad.size());
      double                           V = 0;
      for (const auto &cell : part.dof_handler.active_cell_iterators())
        if (cell->is_locally_owned())
          for (const auto f : cell->face_indices())
            if (cell->face(f)->at_boundary() &&
                cell->face(f)->boundary_id() ==
                  static_cast<unsigned int>(parameters.cavity_id))
              {
                ffv.reinit(cell, f);
                ffv[disp].get_function_gradients(u, g);
                ffv[disp].get_function_values(u, v);
                for (unsigned int q = 0; q < face_quad.size(); ++q)
                  {
                    const Tensor<2, dim> F =
                      unit_symmetric_tensor<dim>() + g[q];
                    const Tensor<1, dim> nda =
                      determinant(F) *
                      (transpose(invert(F)) * ffv.normal_vector(q)) *
                      ffv.JxW(q);
                    // z (3D) or y (2D: the area between the surface and the
                    // base line)
                    const unsigned int h = dim - 1;
                    const double       z = ffv.quadrature_point(q)[h] + v[q][h];
                    // The solid's outward normal points into the cavity.
                    V -= (z - parameters.cavity_base) * nda[h];
                  }
              }
      return Utilities::MPI::sum(V, comm);
    }

    template <int dim>
    std::vector<Point<3>>
    QuasiStaticSolver<dim>::probe_positions() const
    {
      std::vector<Point<3>>             out;
      const std::vector<Tensor<1, dim>> u = probes->displacements(solution);
      for (unsigned int i = 0; i < probes->size(); ++i)
        {
          Point<3> x;
          for (unsigned int d = 0; d < dim; ++d)
            x[d] = probes->reference_points()[i][d] + u[i][d];
          out.push_back(x);
        }
      return out;
    }

    template <int dim>
    double
    QuasiStaticSolver<dim>::displacement_norm() const
    {
      TrilinosWrappers::MPI::Vector u(part.owned, comm);
      u = solution;
      return u.l2_norm();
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

    template <int dim>
    LoadLevelResult
    QuasiStaticSolver<dim>::current_result(const double load) const
    {
      LoadLevelResult res;
      res.load            = load;
      res.cavity_volume   = cavity_volume();
      res.cavity_pressure = nan;
      if (volume_control)
        res.cavity_pressure = cavity_pressure;
      else if (parameters.cavity_id >= 0 &&
               parameters.pressure.count(
                 static_cast<unsigned int>(parameters.cavity_id)) > 0)
        res.cavity_pressure =
          load * parameters.pressure.at(
                   static_cast<unsigned int>(parameters.cavity_id));
      res.probe_positions = probe_positions();
      return res;
    }

    template <int dim>
    void
    QuasiStaticSolver<dim>::record_level(const double load)
    {
      const LoadLevelResult res = current_result(load);
      results.push_back(res);
      std::vector<double> row = {load,
                                 res.cavity_volume / units::mL,
                                 res.cavity_pressure / units::kPa};
      for (const auto &x : res.probe_positions)
        for (unsigned int d = 0; d < 3; ++d)
          row.push_back(x[d] / units::mm);
      level_series.add_row(row);
      if (Utilities::MPI::this_mpi_process(comm) == 0)
        level_series.flush();

      log << "  load " << std::setw(8) << load;
      if (parameters.cavity_id >= 0)
        log << "  cavity volume " << std::setprecision(6)
            << res.cavity_volume / units::mL << " mL";
      if (volume_control)
        log << "  cavity pressure " << cavity_pressure / units::kPa << " kPa";
      for (unsigned int i = 0; i < res.probe_positions.size(); ++i)
        log << "  " << parameters.probes[i].name << " = ("
            << res.probe_positions[i][0] / units::mm << ", "
            << res.probe_positions[i][1] / units::mm << ", "
            << res.probe_positions[i][2] / units::mm << ") mm";
      log << "\n";
    }

    template <int dim>
    void
    QuasiStaticSolver<dim>::write_output(const double       load,
                                         const unsigned int index)
    {
      if (!parameters.write_vtu)
        return;
      // on the reference mesh (warp by the displacement), the time being the
      // load
      output.write(solution,
                   load,
                   index,
                   false,
                   load,
                   parameters.active_tension,
                   {},
                   [&](DataOut<dim> &data_out) {
                     if (mixed)
                       data_out.add_data_vector(pressure_dof_handler,
                                                pressure,
                                                "pressure");
                   });
    }

    template <int dim>
    void
    QuasiStaticSolver<dim>::run()
    {
      solution = 0;
      if (mixed)
        pressure = 0;
      cavity_pressure = 0;
      load_path.assign(1, {0.0, 0.0});
      record_level(0.0);
      reference_volume = results.back().cavity_volume;
      write_output(0.0, 0);

      double       lambda = 0;
      double       dl     = 1.0 / parameters.initial_load_steps;
      unsigned int level  = 0;
      for (const double target : parameters.load_levels)
        {
          while (lambda < target - 1e-14)
            {
              const double step = std::min(dl, target - lambda);
              TrilinosWrappers::MPI::Vector saved;
              pack_state(saved);
              const double saved_cavity_pressure = cavity_pressure;
              StepStats    stats;
              Timer        step_timer;
              const bool   ok = newton(lambda + step, stats);
              total_newton += stats.newton_iterations;
              total_linear += stats.linear_iterations;
              if (ok)
                {
                  lambda += step;
                  ++n_load_steps;
                  log << "  step " << n_load_steps << ": load " << lambda
                      << ", " << stats.newton_iterations << " Newton, "
                      << stats.linear_iterations << " linear iterations, "
                      << "residual " << stats.residual / reference_residual
                      << "\n";
                  step_series.add_row({double(n_load_steps),
                                       lambda,
                                       double(stats.newton_iterations),
                                       double(stats.linear_iterations),
                                       stats.residual / reference_residual,
                                       step_timer.wall_time()});
                  if (Utilities::MPI::this_mpi_process(comm) == 0)
                    step_series.flush();
                  load_path.emplace_back(lambda, displacement_norm());
                  if (stats.newton_iterations <= 5)
                    dl = std::min(1.5 * dl, 1.0);
                }
              else
                {
                  unpack_state(saved, solution, pressure);
                  cavity_pressure = saved_cavity_pressure;
                  ++n_cuts;
                  dl = 0.5 * step;
                  log << "  Newton failed at load " << lambda + step
                      << "; cutting the load step to " << dl << "\n";
                  if (Utilities::MPI::this_mpi_process(comm) == 0)
                    step_series.flush();
                  if (dl < parameters.minimum_load_step)
                    throw InputError(failure_message(lambda, lambda + step));
                }
            }
          ++level;
          record_level(target);
          write_output(target, level);
        }
      if (Utilities::MPI::this_mpi_process(comm) == 0)
        step_series.flush();
    }

    template <int dim>
    void
    QuasiStaticSolver<dim>::fill_summary(Summary &s) const
    {
      s.set("structure_cells", double(part.tria.n_global_active_cells()));
      s.set("structure_dofs",
            double(part.dof_handler.n_dofs() +
                   (mixed ? pressure_dof_handler.n_dofs() : 0)));
      if (mixed)
        s.set("structure_pressure_dofs", double(pressure_dof_handler.n_dofs()));
      s.set("element_degree", double(parameters.degree));
      s.set("load_steps", double(n_load_steps));
      s.set("load_step_cuts", double(n_cuts));
      s.set("newton_iterations", double(total_newton));
      s.set("linear_iterations", double(total_linear));
      s.set("linear_iterations_per_newton",
            total_newton > 0 ? double(total_linear) / total_newton : 0.0);
      s.set("linear_iterations_per_newton_max", double(max_linear_newton));
      s.set("assembly_seconds", assembly_seconds);
      s.set("assembly_cells_per_second",
            assembly_seconds > 0
              ? n_assemblies * double(part.tria.n_global_active_cells()) /
                  assembly_seconds
              : 0.0);
      s.set("linear_solve_seconds", solve_seconds);
      s.set("setup_seconds", setup_seconds);
      if (dim == 3)
        s.set("fibre_orthonormality_error",
              part.fibres.orthonormality_error(comm));
      {
        // The relative volume change of the whole body, int (J - 1) dX /
        // int dX (0 for an incompressible material; the mixed formulation
        // makes it int (exp(p/Beta) - 1) dX / int dX exactly).
        const QGaussSimplex<dim>    quad(parameters.quadrature_points + 1);
        FEValues<dim>               fev(*part.mapping,
                          *part.fe,
                          quad,
                          update_gradients | update_JxW_values);
        std::vector<Tensor<2, dim>> g(quad.size());
        double                      V = 0, dV = 0;
        for (const auto &cell : part.dof_handler.active_cell_iterators())
          if (cell->is_locally_owned())
            {
              fev.reinit(cell);
              fev[FEValuesExtractors::Vector(0)].get_function_gradients(
                solution, g);
              for (unsigned int q = 0; q < quad.size(); ++q)
                {
                  V += fev.JxW(q);
                  dV +=
                    (determinant(unit_symmetric_tensor<dim>() + g[q]) - 1.0) *
                    fev.JxW(q);
                }
            }
        s.set("body_volume_change",
              Utilities::MPI::sum(dV, comm) / Utilities::MPI::sum(V, comm));
      }
      if (parameters.fibre_rule == "laplace_transmural")
        {
          s.set("transmural_phi_min", part.fibres.phi_min);
          s.set("transmural_phi_max", part.fibres.phi_max);
          if (part.fibres.land_rule_angle_mean >= 0)
            s.set("fibre_angle_to_land_rule_mean_deg",
                  part.fibres.land_rule_angle_mean);
        }
      const LoadLevelResult &last = results.back();
      for (unsigned int i = 0; i < parameters.probes.size(); ++i)
        {
          const std::string &name = parameters.probes[i].name;
          s.set(name + "_x_mm", last.probe_positions[i][0] / units::mm);
          s.set(name + "_y_mm", last.probe_positions[i][1] / units::mm);
          s.set(name + "_z_mm", last.probe_positions[i][2] / units::mm);
        }
      if (parameters.cavity_id >= 0)
        {
          s.set("cavity_volume_reference_ml", reference_volume / units::mL);
          s.set("cavity_volume_ml", last.cavity_volume / units::mL);
          if (std::isfinite(last.cavity_pressure))
            s.set("cavity_pressure_kpa", last.cavity_pressure / units::kPa);
          if (volume_control)
            for (unsigned int k = 1; k < results.size(); ++k)
              s.set("cavity_pressure_level_" + std::to_string(k) + "_kpa",
                    results[k].cavity_pressure / units::kPa);
        }
      if (parameters.thick_sphere)
        fill_thick_sphere_summary(s);
      if (parameters.thick_cylinder)
        {
          // the inner radius at every level against the closed form
          const double A = parameters.annulus_radii[0] * parameters.length_unit;
          const double B = parameters.annulus_radii[1] * parameters.length_unit;
          const double mu    = parameters.materials.at(0).a;
          double       worst = 0, a = A, a_exact = A;
          for (const auto &r : results)
            {
              if (r.load <= 0)
                continue;
              const Point<3> O(parameters.annulus_centre[0] *
                                 parameters.length_unit,
                               parameters.annulus_centre[1] *
                                 parameters.length_unit,
                               0);
              a       = (r.probe_positions[0] - O).norm();
              a_exact = thick_cylinder::inner_radius(
                r.load * parameters.pressure.at(1), A, B, mu);
              worst = std::max(worst, std::abs(a - a_exact) / (a_exact - A));
            }
          s.set("thick_cylinder_radius_error_max", worst);
          s.set("thick_cylinder_inner_radius_mm", a / units::mm);
          s.set("thick_cylinder_inner_radius_exact_mm", a_exact / units::mm);
        }
      if (parameters.klotz)
        {
          // Klotz et al. 2006: EDP = A_n EDV_n^B_n, EDV_n = (V-V0)/(V30-V0),
          // with V0 the unloaded model volume (the seed paper's convention).
          // Under volume control V30 is interpolated linearly between the
          // levels whose pressures bracket 30 mmHg.
          const double An = 27.78, Bn = 2.76;
          require(volume_control ||
                    parameters.pressure.count(
                      static_cast<unsigned int>(parameters.cavity_id)) > 0,
                  "Structure/Measurements/Klotz: the cavity boundary carries "
                  "no Pressure and no Cavity volume");
          double V30 = nan;
          for (unsigned int k = 0; k < results.size() && !std::isfinite(V30);
               ++k)
            {
              const double p1 = results[k].cavity_pressure / units::mmHg;
              // under volume control the pressure is solved for: to the
              // Newton tolerance (about 1e-7 relative), well inside 1e-4 mmHg
              if (std::abs(p1 - 30.0) < (volume_control ? 1e-4 : 1e-6))
                V30 = results[k].cavity_volume;
              else if (volume_control && k > 0 &&
                       results[k - 1].cavity_pressure / units::mmHg < 30.0 &&
                       p1 > 30.0)
                {
                  const double p0 =
                    results[k - 1].cavity_pressure / units::mmHg;
                  V30 =
                    results[k - 1].cavity_volume +
                    (30.0 - p0) / (p1 - p0) *
                      (results[k].cavity_volume - results[k - 1].cavity_volume);
                }
            }
          require(
            std::isfinite(V30),
            volume_control
              ? "Structure/Measurements/Klotz: no load level reaches 30 mmHg "
                "(raise Cavity volume)"
              : "Structure/Measurements/Klotz: no load level gives 30 mmHg");
          double       e_all = 0, e_525 = 0;
          unsigned int n_all = 0, n_525 = 0;
          CsvSeries    klotz(parameters.output_directory + "/klotz.csv",
                          {"pressure_mmhg",
                              "volume_ml",
                              "edv_normalized",
                              "klotz_pressure_mmhg"});
          for (const auto &r : results)
            {
              const double p = r.cavity_pressure / units::mmHg;
              const double En =
                (r.cavity_volume - reference_volume) / (V30 - reference_volume);
              const double pk = An * std::pow(std::max(En, 0.0), Bn);
              klotz.add_row({p, r.cavity_volume / units::mL, En, pk});
              // 1e-4 mmHg: the pressures of volume-controlled levels (above)
              if (p < 5.0 - 1e-4)
                continue;
              e_all += (p - pk) * (p - pk);
              ++n_all;
              if (p <= 25.0 + 1e-4)
                {
                  e_525 += (p - pk) * (p - pk);
                  ++n_525;
                }
              if (!volume_control)
                s.set("volume_at_" + std::to_string(int(std::round(p))) +
                        "_mmhg_ml",
                      r.cavity_volume / units::mL);
            }
          if (Utilities::MPI::this_mpi_process(comm) == 0)
            klotz.flush();
          s.set("klotz_rmse_mmhg", std::sqrt(e_all / std::max(1u, n_all)));
          s.set("klotz_rmse_5_25_mmhg", std::sqrt(e_525 / std::max(1u, n_525)));
        }
      s.set("structure_state_checksum", state_checksum());
    }

    template <int dim>
    std::string
    QuasiStaticSolver<dim>::state_checksum() const
    {
      // the owned displacement (and pressure) entries of each rank in index
      // order, hashed in rank order
      std::uint64_t h = binary::fnv1a(nullptr, 0);
      for (const auto i : part.owned)
        {
          const double v = solution[i];
          h              = binary::fnv1a(&v, sizeof(double), h);
        }
      if (mixed)
        for (const auto i : pressure_owned)
          {
            const double v = pressure[i];
            h              = binary::fnv1a(&v, sizeof(double), h);
          }
      return binary::checksum_over_ranks(h, comm);
    }
    template <int dim>
    void
    QuasiStaticSolver<dim>::fill_failure_summary(Summary &s) const
    {
      s.set("structure_cells", double(part.tria.n_global_active_cells()));
      s.set("element_degree", double(parameters.degree));
      s.set("load_steps", double(n_load_steps));
      s.set("load_step_cuts", double(n_cuts));
      s.set("newton_iterations", double(total_newton));
      s.set("failed_at_load", failed_load);
      s.set("last_converged_load", last_converged.load);
      if (parameters.cavity_id >= 0)
        s.set("last_converged_cavity_volume_ml",
              last_converged.cavity_volume / units::mL);
      if (std::isfinite(last_converged.cavity_pressure))
        s.set("last_converged_cavity_pressure_kpa",
              last_converged.cavity_pressure / units::kPa);
      for (unsigned int i = 0; i < parameters.probes.size(); ++i)
        for (unsigned int d = 0; d < 3; ++d)
          s.set("last_converged_" + parameters.probes[i].name + "_" +
                  std::string(1, char('x' + d)) + "_mm",
                last_converged.probe_positions[i][d] / units::mm);
      s.set("last_converged_min_det_f", last_min_jacobian);
      if (std::isfinite(load_slope_ratio))
        s.set("load_slope_ratio", load_slope_ratio);
      s.set("limit_load_suspected", limit_suspected ? 1.0 : 0.0);
    }

    template <int dim>
    void
    QuasiStaticSolver<dim>::fill_thick_sphere_summary(Summary &s) const
    {
      const double lu   = parameters.length_unit;
      const double A    = parameters.annulus_radii[0] * lu,
                   B    = parameters.annulus_radii[1] * lu;
      const double   mu = parameters.materials.at(0).a;
      const Point<3> O(parameters.annulus_centre[0] * lu,
                       parameters.annulus_centre[1] * lu,
                       parameters.annulus_centre[2] * lu);
      const double   a_limit = thick_sphere::limit_radius(A, B, mu);
      const double   p_limit = thick_sphere::inner_pressure(a_limit, A, B, mu);
      s.set("thick_sphere_limit_pressure_exact_kpa", p_limit / units::kPa);
      s.set("thick_sphere_limit_radius_exact_mm", a_limit / units::mm);
      std::vector<double> a, p;
      for (const auto &r : results)
        {
          a.push_back((r.probe_positions[0] - O).norm());
          p.push_back(r.cavity_pressure);
        }
      double worst = 0;
      if (!volume_control)
        {
          // the inner radius at every level against the closed form
          double a_exact = A;
          for (unsigned int k = 1; k < a.size(); ++k)
            {
              a_exact = p[k] < p_limit
                          ? thick_sphere::inner_radius(p[k], A, B, mu)
                          : nan;
              worst = std::max(worst, std::abs(a[k] - a_exact) / (a_exact - A));
            }
          s.set("thick_sphere_radius_error_max",
                std::isfinite(worst) ? worst : 1e300);
          s.set("thick_sphere_inner_radius_mm", a.back() / units::mm);
          s.set("thick_sphere_inner_radius_exact_mm", a_exact / units::mm);
          return;
        }
      // the cavity pressure against p(a) at the measured inner radius
      unsigned int k_max = 0;
      for (unsigned int k = 1; k < a.size(); ++k)
        {
          worst =
            std::max(worst,
                     std::abs(p[k] -
                              thick_sphere::inner_pressure(a[k], A, B, mu)) /
                       p_limit);
          if (p[k] > p[k_max])
            k_max = k;
        }
      s.set("thick_sphere_pressure_error_max", worst);
      // the largest level pressure, refined by the parabola p(a) through it
      // and its neighbours
      double a_top = a[k_max], p_top = p[k_max];
      if (k_max > 0 && k_max + 1 < a.size())
        {
          const double x0 = a[k_max - 1], x1 = a[k_max], x2 = a[k_max + 1];
          const double f01  = (p[k_max] - p[k_max - 1]) / (x1 - x0);
          const double f12  = (p[k_max + 1] - p[k_max]) / (x2 - x1);
          const double f012 = (f12 - f01) / (x2 - x0);
          if (f012 < 0)
            {
              a_top = 0.5 * (x0 + x1) - f01 / (2 * f012);
              p_top = p[k_max - 1] + f01 * (a_top - x0) +
                      f012 * (a_top - x0) * (a_top - x1);
            }
        }
      s.set("thick_sphere_limit_pressure_kpa", p_top / units::kPa);
      s.set("thick_sphere_limit_radius_mm", a_top / units::mm);
    }

    template class QuasiStaticSolver<2>;
    template class QuasiStaticSolver<3>;
  } // namespace structure
} // namespace ifed
