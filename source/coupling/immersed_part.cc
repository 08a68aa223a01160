#include <deal.II/base/function_parser.h>
#include <deal.II/base/timer.h>

#include <deal.II/numerics/vector_tools.h>

#include <ifed/base/exceptions.h>
#include <ifed/base/strings.h>
#include <ifed/coupling/immersed_part.h>
#include <ifed/coupling/interaction_rules.h>
#include <ifed/structure/mesh.h>

#include <cmath>
#include <set>
#include <sstream>

#include <Epetra_Vector.h>

namespace ifed
{
  namespace coupling
  {
    using namespace dealii;

    template <int dim>
    ImmersedPart<dim>::ImmersedPart(
      const std::string                    &name,
      const bool                            named,
      const structure::StructureParameters &structure_parameters,
      const fluid::FluidParameters         &fluid_parameters,
      const CouplingParameters             &parameters,
      fluid::NestedGrids<dim>              &levels,
      const MPI_Comm                        comm,
      ConditionalOStream                   &log)
        : part_name(name)
        , named(named)
        , sp(structure_parameters)
        , fp(fluid_parameters)
        , prm(parameters)
        , comm(comm)
        , log(log)
        , part(sp, comm)
        , output(part, sp.output_directory, named ? name : "structure")
        , levels(levels)
        , fluid(levels.finest())
    {
      require(prm.interaction != "elemental" || prm.consistent_mass ||
                sp.degree == 1,
              "Coupling/Mass matrix = lumped with Interaction = elemental "
              "needs Structure/Element degree = 1: the "
              "P2 nodal-quadrature mass is not the row sum of the Gauss-point "
              "projection (a P2 vertex function "
              "integrates to 0 on a triangle, to a negative value on a "
              "tetrahedron), so the vertices would not "
              "follow the fluid; use Mass matrix = consistent");
      require(!sp.mixed_pressure,
              "Structure/Discretisation/Volumetric formulation = mixed is for "
              "quasi-static scenes; the coupling "
              "takes pointwise or mean dilatation");
      // the boundary traction of split forces takes each cell's first fibre
      // frame
      require(!prm.split_forces || (sp.fibre_rule != "land_ellipsoid" &&
                                    sp.fibre_rule != "laplace_transmural"),
              "Coupling/Split forces = true with Structure/Fibres/Rule = " +
                sp.fibre_rule +
                ": the boundary traction takes one fibre frame per cell (exact "
                "for the rules constant and file, "
                "whose frames are constant in a cell), this rule's vary within "
                "it; set Split forces = false");
    }

    template <int dim>
    ImmersedPart<dim>::~ImmersedPart() = default;

    template <int dim>
    void
    ImmersedPart<dim>::setup_structure()
    {
      denser_than_fluid = check_excess_mass();
      setup_part();
      add_forces();
      require(sp.dirichlet.empty(),
              "Structure/Boundary conditions/Dirichlet: an immersed structure "
              "has no fixed DoFs (hold it with "
              "Tethers or Normal springs instead)");

      find_owned_nodes();
    }

    template <int dim>
    void
    ImmersedPart<dim>::setup_coupling(const int reach)
    {
      setup_transfer(reach);
      warn_if_kernel_unstable_at_walls();

      if (prm.interaction == "elemental" && prm.consistent_mass)
        mass_solver.initialize(part, sp.degree + 1);

      reinit_vectors();
      if (prm.interaction == "elemental")
        setup_elemental();
      if (prm.split_forces)
        {
          require(!sp.mean_dilatation,
                  "Coupling/Split forces = true: the boundary traction is the "
                  "pointwise law's; "
                  "set Structure/Volumetric formulation back to pointwise");
          interior_load.reinit(part.owned, comm);
          setup_boundary_faces();
        }
      if (!trim(prm.initial_displacement).empty())
        interpolate_initial_displacement();

      setup_series();
      prepare_points(displacement, false, checked_node_positions(displacement));
      interpolate_velocity(fluid.state().u, velocity, velocity_history);
      if (denser_than_fluid)
        excess_mass =
          std::make_unique<ExcessMass<dim>>(part,
                                            prm.structure_density,
                                            fp.density,
                                            prm.excess_mass_frequency,
                                            displacement,
                                            velocity);
      initial_measure  = structure_measure();
      initial_enclosed = enclosed_measure();

      record();
      write_structure(vtu_count++);
      log << "Coupling: " << (named ? "part " + part_name + ", " : "")
          << Utilities::MPI::sum(nodes.size(), comm) << " nodes, "
          << prm.interaction << " coupling, kernel " << prm.kernel
          << ", dt = " << fp.time_step << "\n";
    }

    template <int dim>
    double
    ImmersedPart<dim>::largest_beta() const
    {
      double beta = 0;
      for (const auto &m : sp.materials)
        beta = std::max(beta, m.second.beta);
      return beta;
    }

    template <int dim>
    double
    ImmersedPart<dim>::stable_time_step() const
    {
      return prm.stability_constant * fluid.cell_size() *
             std::sqrt(fp.density / largest_beta());
    }

    template <int dim>
    void
    ImmersedPart<dim>::check_time_step(const double dt) const
    {
      // explicit coupling is stable only below the volumetric estimate
      const double beta  = largest_beta();
      const double limit = stable_time_step();
      if (dt > limit)
        {
          std::ostringstream s;
          if (named)
            s << "Structure/" << part_name << ": ";
          s << "Fluid/Time/Time step = " << dt
            << " is above the volumetric stability estimate of explicit "
            << "coupling, Coupling/Stability constant * h * sqrt(rho / Beta) = "
            << prm.stability_constant << " * " << fluid.cell_size()
            << " * sqrt(" << fp.density << " / " << beta << ") = " << limit
            << " s: use a Time step <= " << limit << " or a smaller Beta";
          throw InputError(s.str());
        }
    }

    template <int dim>
    void
    ImmersedPart<dim>::setup_part()
    {
      Triangulation<dim> serial;
      structure::build_serial_mesh(sp, sp.output_directory, comm, serial);
      structure::check_mesh_against_parameters(
        serial, sp, sp.mesh_file.empty() ? sp.mesh_source : sp.mesh_file);
      part.setup(serial);
    }

    template <int dim>
    void
    ImmersedPart<dim>::add_forces()
    {
      forces.add(std::make_unique<structure::ElasticForce<dim>>(
        part, sp.active_tension, sp.mean_dilatation, false));
      if (!sp.pressure.empty())
        forces.add(
          std::make_unique<structure::FollowerPressure<dim>>(part,
                                                             sp.pressure));
      if (!sp.springs.empty())
        forces.add(
          std::make_unique<structure::NormalSprings<dim>>(part, sp.springs));
      if (!sp.tethers.empty())
        forces.add(std::make_unique<structure::Tether<dim>>(part,
                                                            sp.tethers,
                                                            Tensor<1, dim>()));
      if (!sp.body_damping.empty())
        forces.add(
          std::make_unique<structure::BodyDamping<dim>>(part, sp.body_damping));
    }

    template <int dim>
    void
    ImmersedPart<dim>::find_owned_nodes()
    {
      std::vector<types::global_dof_index> ind(part.fe->n_dofs_per_cell());
      std::set<types::global_dof_index>    seen;
      const unsigned int                   n_nodes = ind.size() / dim;
      for (const auto &cell : part.dof_handler.active_cell_iterators())
        if (cell->is_locally_owned())
          {
            cell->get_dof_indices(ind);
            for (unsigned int node = 0; node < n_nodes; ++node)
              {
                std::array<types::global_dof_index, dim> dofs;
                for (unsigned int c = 0; c < dim; ++c)
                  dofs[c] = ind[part.fe->component_to_system_index(c, node)];
                if (part.owned.is_element(dofs[0]) &&
                    seen.insert(dofs[0]).second)
                  nodes.push_back(dofs);
              }
          }
      // their local indices in owned vectors (all of the part's owned
      // layout) and in the ghosted reference positions
      const TrilinosWrappers::MPI::Vector owned_layout(part.owned, comm);
      const Epetra_BlockMap &owned_map = owned_layout.trilinos_partitioner(),
                            &reference_map =
                              part.reference_position.trilinos_partitioner();
      for (const auto &dofs : nodes)
        {
          std::array<int, dim> o, r;
          for (unsigned int c = 0; c < dim; ++c)
            {
              o[c] = owned_map.LID(
                static_cast<TrilinosWrappers::types::int_type>(dofs[c]));
              r[c] = reference_map.LID(
                static_cast<TrilinosWrappers::types::int_type>(dofs[c]));
            }
          node_owned_lids.push_back(o);
          node_reference_lids.push_back(r);
        }
    }

    template <int dim>
    int
    ImmersedPart<dim>::kernel_reach() const
    {
      return Kernel(prm.kernel).reach();
    }

    template <int dim>
    void
    ImmersedPart<dim>::setup_transfer(const int reach)
    {
      MacGrid grid{fluid.layout(), fluid.lower_corner(), fluid.cell_size()};
      for (unsigned int side = 0; side < 6; ++side)
        if (prm.wall_contact[side])
          {
            require(side < 2 * dim && fp.side_type[side] == "wall",
                    std::string("Coupling/Wall contact: side ") +
                      fluid::side_name(side) +
                      " is not a wall of the fluid box (Fluid/Boundary/" +
                      fluid::side_name(side) + " = " +
                      (side < 2 * dim ? fp.side_type[side]
                                      : std::string("none in 2D")) +
                      ")");
            require(!levels.refined() || levels.box_on_domain_wall()[side],
                    std::string("Coupling/Wall contact: the Fluid/Refinement "
                                "box does not reach side ") +
                      fluid::side_name(side));
            grid.contact[side] = true;
          }
      transfer =
        std::make_unique<MacTransfer<dim>>(grid, Kernel(prm.kernel), reach);
    }

    template <int dim>
    void
    ImmersedPart<dim>::warn_if_kernel_unstable_at_walls()
    {
      const bool touches_wall =
        std::find(prm.wall_contact.begin(), prm.wall_contact.end(), true) !=
        prm.wall_contact.end();
      if (touches_wall && (prm.kernel == "IB_3" || prm.kernel == "IB_4" ||
                           prm.kernel == "IB_6"))
        {
          warning = "kernel " + prm.kernel +
                    " with a structure at a wall (Wall contact): on the "
                    "elastic band clamped between walls the "
                    "explicit coupling with IB_3, IB_4 and IB_6 was unstable "
                    "below the volumetric estimate (down to a "
                    "quarter of it; PIECEWISE_LINEAR and BSPLINE_3 stable "
                    "above it, doc/verification.md); if the run "
                    "stops, take one of those or a smaller Time step";
          log << "Coupling: warning: " << warning << "\n";
        }
    }

    template <int dim>
    void
    ImmersedPart<dim>::reinit_vectors()
    {
      displacement.reinit(part.owned, comm);
      velocity.reinit(part.owned, comm);
      half_velocity.reinit(part.owned, comm);
      force_density.reinit(part.owned, comm);
      setup_momentum_weights();
      load.reinit(part.owned, comm);
      ghosted_u.reinit(part.owned, part.relevant, comm);
      ghosted_v.reinit(part.owned, part.relevant, comm);
      ghosted_work.reinit(part.owned, part.relevant, comm);
      load_scratch.reinit(part.owned, comm);
    }

    template <int dim>
    void
    ImmersedPart<dim>::interpolate_initial_displacement()
    {
      FunctionParser<dim> u0(dim);
      try
        {
          u0.initialize(dim == 2 ? "x,y" : "x,y,z",
                        prm.initial_displacement,
                        {});
        }
      catch (...)
        {
          throw InputError("Coupling/Initial displacement: cannot parse <" +
                           prm.initial_displacement + "> as " +
                           std::to_string(dim) + " expressions in x, y" +
                           (dim == 3 ? ", z" : ""));
        }
      VectorTools::interpolate(*part.mapping,
                               part.dof_handler,
                               u0,
                               displacement);
    }

    template <int dim>
    void
    ImmersedPart<dim>::setup_series()
    {
      std::vector<std::string> columns{"step",
                                       "t",
                                       dim == 2 ? "structure_area"
                                                : "structure_volume",
                                       "enclosed",
                                       "kinetic_energy",
                                       "centroid_x",
                                       "centroid_y"};
      if (dim == 3)
        columns.push_back("centroid_z");
      columns.push_back("force_x");
      columns.push_back("force_y");
      if (dim == 3)
        columns.push_back("force_z");
      for (unsigned int d = 0; d < dim; ++d)
        columns.push_back(std::string("traction_") + "xyz"[d]);
      columns.push_back("min_J");
      if (!sp.probes.empty())
        probes = std::make_unique<structure::MeshProbes<dim>>(part, sp.probes);
      for (const auto &probe : sp.probes)
        for (unsigned int d = 0; d < dim; ++d)
          columns.push_back(probe.name + "_u" + std::string(1, "xyz"[d]));
      if (Utilities::MPI::this_mpi_process(comm) == 0)
        series = CsvSeries(sp.output_directory + "/" +
                             (named ? part_name : std::string("structure")) +
                             "_series.csv",
                           columns);
    }

    template <int dim>
    bool
    ImmersedPart<dim>::check_excess_mass() const
    {
      bool denser = false;
      for (const auto &d : prm.structure_density)
        {
          const std::string material =
            "Coupling/Structure density: material " + std::to_string(d.first);
          require(sp.materials.count(d.first) > 0,
                  material + " is not in Structure/Materials/Material ids");
          std::ostringstream s;
          s << material << " has " << d.second
            << " kg/m^3, less than the fluid's Density = " << fp.density
            << ": a structure lighter than the fluid is not supported (its "
               "excess mass would be negative)";
          require(d.second >= fp.density, s.str());
          denser = denser || d.second > fp.density;
        }
      if (!denser)
        return false;
      require(prm.excess_mass_frequency > 0,
              "Coupling/Structure density: a material is denser than the "
              "fluid, and its excess mass needs the "
              "springs that hold it: set Coupling/Excess mass frequency (Hz; "
              "e.g. 50)");
      const double omega_dt =
        2 * M_PI * prm.excess_mass_frequency * fp.time_step;
      if (omega_dt >= 2)
        {
          std::ostringstream s;
          s << "Coupling/Excess mass frequency = " << prm.excess_mass_frequency
            << " Hz: its springs need 2 pi f Time step < 2, here " << omega_dt
            << ": use a frequency below " << 1 / (M_PI * fp.time_step)
            << " Hz or a smaller Fluid/Time/Time step";
          throw InputError(s.str());
        }
      return true;
    }

    template <int dim>
    Tensor<1, dim>
    ImmersedPart<dim>::start_momentum() const
    {
      return end_momentum_known ? end_momentum : momentum(velocity);
    }

    template <int dim>
    void
    ImmersedPart<dim>::predict_midpoint(const double dt)
    {
      midpoint_displacement = displacement;
      midpoint_displacement.add(0.5 * dt, velocity);
      part.import_ghosts(midpoint_displacement, ghosted_u);
      part.import_ghosts(velocity, ghosted_v);
    }

    template <int dim>
    void
    ImmersedPart<dim>::compute_forces(const double t, const double dt)
    {
      compute_midpoint_forces(t, dt);
      // the net force of the part on the fluid (0 for internal forces)
      load_size = 0;
      for (unsigned int c = 0; c < dim; ++c)
        last_total_force[c] = 0;
      sum_net_force(load.trilinos_vector()[0], t, dt);
    }

    template <int dim>
    void
    ImmersedPart<dim>::compute_midpoint_forces(const double t, const double dt)
    {
      Timer timer;
      part.set_time(t + 0.5 * dt);
      try
        {
          forces.compute_force(
            part, ghosted_u, ghosted_v, t + 0.5 * dt, 1.0, load);
          if (prm.split_forces)
            split_boundary_forces(ghosted_u);
        }
      catch (const structure::NonPhysicalDeformation &e)
        {
          stop_run("Coupling: at step " + std::to_string(n_steps) +
                   " (t = " + std::to_string(t) + ") the " + described() +
                   " is inverted (" + e.what() +
                   "); reduce Fluid/Time/Time step or raise the resolution "
                   "(the series so far is kept)");
        }
      if (excess_mass)
        excess_mass->step(midpoint_displacement, dt, load);
      force_seconds += timer.wall_time();
    }

    template <int dim>
    void
    ImmersedPart<dim>::sum_net_force(const double *b,
                                     const double  t,
                                     const double  dt)
    {
      for (const auto &node : node_owned_lids)
        for (unsigned int c = 0; c < dim; ++c)
          {
            last_total_force[c] += b[node[c]];
            load_size += std::abs(b[node[c]]);
          }
      for (unsigned int c = 0; c < dim; ++c)
        last_total_force[c] = Utilities::MPI::sum(last_total_force[c], comm);
      load_size       = Utilities::MPI::sum(load_size, comm);
      max_total_force = std::max(max_total_force, last_total_force.norm());
      max_load        = std::max(max_load, load.linfty_norm());
      if (prm.average_from >= 0 && t + 0.5 * dt >= prm.average_from)
        {
          force_integral += dt * last_total_force;
          averaged_time += dt;
        }
    }

    template <int dim>
    void
    ImmersedPart<dim>::spread_forces(std::array<std::vector<double>, 3> &w)
    {
      // the routing and stencils of the midpoint also serve the corrector's
      // interpolation
      Timer timer;
      prepare_points(midpoint_displacement, prm.split_forces);
      routing_seconds += timer.wall_time();
      timer.restart();
      if (prm.interaction == "elemental")
        spread_elemental(w);
      else
        {
          const double               *b = load.trilinos_vector()[0];
          std::vector<Tensor<1, dim>> V(nodes.size());
          for (std::size_t q = 0; q < nodes.size(); ++q)
            for (unsigned int c = 0; c < dim; ++c)
              V[q][c] = b[node_owned_lids[q][c]];
          transfer->spread_into_wide(V, w);
        }
      spread_seconds += timer.wall_time();
    }

    template <int dim>
    void
    ImmersedPart<dim>::correct(
      const std::array<std::vector<double>, 3> &mean_velocity,
      const double                              dt)
    {
      interpolate_velocity(mean_velocity, half_velocity, half_velocity_history);
      displacement.add(dt, half_velocity);
      ++n_steps;
      std::vector<Point<dim>> end_positions =
        checked_node_positions(displacement);
      Timer timer;
      prepare_points(displacement, false, std::move(end_positions));
      routing_seconds += timer.wall_time();
    }

    template <int dim>
    void
    ImmersedPart<dim>::update_velocity(
      const std::array<std::vector<double>, 3> &v)
    {
      interpolate_velocity(v, velocity, velocity_history);
      recent_kinetic_energy.push_back(kinetic_energy());
      if (recent_kinetic_energy.size() > 16)
        recent_kinetic_energy.pop_front();
    }

    template <int dim>
    void
    ImmersedPart<dim>::finish_step(const Tensor<1, dim> &momentum_at_start,
                                   const double          t,
                                   const double          dt)
    {
      update_traction(momentum_at_start, t, dt);
      write_step_outputs();
    }

    template <int dim>
    void
    ImmersedPart<dim>::update_traction(const Tensor<1, dim> &momentum_start,
                                       const double          t,
                                       const double          dt)
    {
      // the structure's momentum balance over the step: the fluid's force on it
      // is its momentum rate less the net force it exerts on the fluid
      // (tethers, loads)
      end_momentum       = momentum(velocity);
      end_momentum_known = true;
      last_traction = (end_momentum - momentum_start) / dt - last_total_force;
      if (prm.average_from >= 0 && t + 0.5 * dt >= prm.average_from)
        traction_integral += dt * last_traction;
    }

    template <int dim>
    void
    ImmersedPart<dim>::write_step_outputs()
    {
      if (n_steps % prm.series_interval == 0 || levels.finished())
        record();
      if (fp.vtu_interval > 0 && n_steps % fp.vtu_interval == 0)
        try
          {
            write_structure(vtu_count++);
          }
        catch (const structure::NonPhysicalDeformation &e)
          {
            stop_run("Coupling: at step " + std::to_string(n_steps) +
                     " (t = " + std::to_string(fluid.time()) + ") the " +
                     described() + " is inverted (" + e.what() +
                     "); reduce Fluid/Time/Time step or raise the resolution "
                     "(the series so far is kept)");
          }
    }

    template <int dim>
    void
    ImmersedPart<dim>::flush_series() const
    {
      if (Utilities::MPI::this_mpi_process(comm) == 0)
        series.flush();
    }

    template <int dim>
    void
    ImmersedPart<dim>::stop_run(const std::string &message,
                                const bool         diagnose) const
    {
      flush_series();
      throw InputError((named ? "part " + part_name + ": " : std::string()) +
                       message +
                       (diagnose ? instability_diagnosis() : std::string()));
    }

    template <int dim>
    void
    ImmersedPart<dim>::finish()
    {
      if (Utilities::MPI::this_mpi_process(comm) == 0)
        series.flush();
      if (fp.vtu_interval == 0 || n_steps % fp.vtu_interval != 0)
        write_structure(vtu_count++);
    }

    template class ImmersedPart<2>;
    template class ImmersedPart<3>;
  } // namespace coupling
} // namespace ifed
