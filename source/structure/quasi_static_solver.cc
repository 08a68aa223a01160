#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/timer.h>

#include <deal.II/lac/trilinos_sparsity_pattern.h>

#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/numerics/vector_tools.h>

#include <ifed/base/binary_io.h>
#include <ifed/base/exceptions.h>
#include <ifed/base/units.h>
#include <ifed/structure/activation.h>
#include <ifed/structure/mesh.h>
#include <ifed/structure/quasi_static_solver.h>

#include <limits>

#include <Epetra_MultiVector.h>

namespace ifed
{
  namespace structure
  {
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
      setup_part();
      system_owned    = part.owned;
      system_relevant = part.relevant;
      mixed           = parameters.mixed_pressure;
      if (mixed)
        setup_pressure_space();

      setup_system();
      setup_forces();

      if constexpr (dim == 3)
        if (!parameters.fibre_file.empty())
          part.fibres.write_csv(parameters.output_directory + "/" +
                                  parameters.fibre_file,
                                part.dof_handler,
                                comm);

      if (parameters.active_strain_time >= 0)
        log << "Active strain at t = " << parameters.active_strain_time
            << " s\n";

      setup_reference_residual();
      setup_seconds = timer.wall_time();

      log_discretization();

      setup_probes_and_csv_series();
    }

    template <int dim>
    void
    QuasiStaticSolver<dim>::setup_part()
    {
      Triangulation<dim> serial;
      build_serial_mesh(parameters, parameters.output_directory, comm, serial);
      check_mesh_against_parameters(serial,
                                    parameters,
                                    parameters.mesh_file.empty()
                                      ? parameters.mesh_source
                                      : parameters.mesh_file);
      part.setup(serial);
    }

    template <int dim>
    void
    QuasiStaticSolver<dim>::setup_pressure_space()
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

    template <int dim>
    void
    QuasiStaticSolver<dim>::setup_forces()
    {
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
    }

    template <int dim>
    void
    QuasiStaticSolver<dim>::setup_reference_residual()
    {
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
    }

    template <int dim>
    void
    QuasiStaticSolver<dim>::log_discretization() const
    {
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
    }

    template <int dim>
    void
    QuasiStaticSolver<dim>::setup_probes_and_csv_series()
    {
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

    template class QuasiStaticSolver<2>;
    template class QuasiStaticSolver<3>;
  } // namespace structure
} // namespace ifed
