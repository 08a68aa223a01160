// ifed-heart: the registered scene components (structure, fluid).
#include <deal.II/base/mpi.h>

#include <ifed/base/exceptions.h>
#include <ifed/coupling/immersed_scene.h>
#include <ifed/fluid/fluid_parameters.h>
#include <ifed/fluid/navier_stokes.h>
#include <ifed/fluid/nested_grids.h>
#include <ifed/scene/component.h>
#include <ifed/structure/quasi_static_solver.h>
#include <ifed/structure/structure_parameters.h>

#include <algorithm>
#include <sstream>

namespace ifed
{
  namespace
  {
    /** The quasi-static structure: one advance() solves the whole load path. */
    template <int dim>
    class QuasiStaticStructure : public Component
    {
    public:
      QuasiStaticStructure(const structure::StructureParameters &parameters,
                           const SceneContext                   &context)
          : solver(parameters, context.comm, *context.log)
      {
      }
      void
      setup() override
      {
        solver.setup();
      }
      bool
      finished() const override
      {
        return solved;
      }
      void
      advance() override
      {
        solver.run();
        solved = true;
      }
      void
      fill_summary(Summary &summary) const override
      {
        if (solved)
          solver.fill_summary(summary);
        else if (solver.failed())
          solver.fill_failure_summary(summary);
      }
      std::string
      failure_stage(unsigned long long &steps) const override
      {
        if (!solver.failed())
          return "";
        steps = solver.converged_load_steps();
        return "load step";
      }

    private:
      structure::QuasiStaticSolver<dim> solver;
      bool                              solved = false;
    };

    /** The fluid alone: one advance() is one time step of its own loop. */
    template <int dim>
    class Fluid : public Component
    {
    public:
      Fluid(const fluid::FluidParameters &parameters,
            const SceneContext           &context)
          : solver(parameters,
                   context.comm,
                   dealii::Utilities::MPI::this_mpi_process(context.comm) == 0
                     ? context.log->get_stream()
                     : quiet)
      {
      }
      void
      setup() override
      {
        solver.setup();
        solver.start_run();
        started = true;
      }
      bool
      finished() const override
      {
        return solver.finished();
      }
      void
      advance() override
      {
        solver.advance(solver.next_time_step());
      }
      void
      finish() override
      {
        solver.finish_run();
      }
      void
      fill_summary(Summary &summary) const override
      {
        if (started)
          solver.fill_summary(summary);
      }
      bool
      can_checkpoint() const override
      {
        return true;
      }
      void
      save(std::ostream &out) const override
      {
        solver.save_state(out);
      }
      void
      load(std::istream &in) override
      {
        solver.load_state(in);
      }

    private:
      std::ostringstream      quiet; // ranks > 0 do not log
      fluid::NestedGrids<dim> solver;
      bool                    started = false;
    };

    /** The structure immersed in the fluid: one advance() is one FSI step. */
    template <int dim>
    class ImmersedStructure : public Component
    {
    public:
      ImmersedStructure(const std::vector<coupling::PartSpecification> &parts,
                        const bool                                      named,
                        const fluid::FluidParameters                   &fp,
                        const SceneContext                             &context)
          : scene(parts, named, fp, context.comm, *context.log)
      {
      }
      void
      setup() override
      {
        scene.setup();
        started = true;
      }
      bool
      finished() const override
      {
        return scene.finished();
      }
      void
      advance() override
      {
        scene.advance();
      }
      void
      finish() override
      {
        scene.finish();
      }
      void
      fill_summary(Summary &summary) const override
      {
        if (started)
          scene.fill_summary(summary);
      }
      bool
      can_checkpoint() const override
      {
        return true;
      }
      void
      save(std::ostream &out) const override
      {
        scene.save_state(out);
      }
      void
      load(std::istream &in) override
      {
        scene.load_state(in);
      }

    private:
      coupling::ImmersedScene<dim> scene;
      bool                         started = false;
    };

    /** The structure and coupling of each part: Structure and Coupling, or
     * with Structure/Parts those of each Structure/<part>. */
    std::vector<coupling::PartSpecification>
    part_specifications(dealii::ParameterHandler &prm,
                        const SceneContext       &context,
                        const unsigned int        fluid_dim)
    {
      const auto names = structure::StructureParameters::part_names_from(prm);
      std::vector<coupling::PartSpecification> parts;
      for (const std::string &name :
           names.empty() ? std::vector<std::string>{"structure"} : names)
        {
          coupling::PartSpecification p{name, {}, {}};
          if (names.empty())
            {
              p.structure.parse_parameters(prm, context.input_directory);
              p.coupling.parse_parameters(prm);
            }
          else
            {
              p.structure.parse_part_parameters(prm,
                                                name,
                                                context.input_directory);
              p.coupling.parse_part_parameters(prm, name);
            }
          p.structure.output_directory = context.output_directory;
          const std::string where =
            names.empty() ? "Structure" : "Structure/" + name;
          require(p.structure.dimension() == fluid_dim,
                  "Components = structure, fluid, coupling: a " +
                    std::to_string(p.structure.dimension()) + "D structure (" +
                    where + "/Mesh/Source = " + p.structure.mesh_source +
                    ") cannot be immersed in a " + std::to_string(fluid_dim) +
                    "D fluid (Fluid/Dimension = " + std::to_string(fluid_dim) +
                    ")");
          parts.push_back(std::move(p));
        }
      return parts;
    }

    std::unique_ptr<Component>
    create_coupling(dealii::ParameterHandler &prm, const SceneContext &context)
    {
      fluid::FluidParameters fp;
      fp.parse_parameters(prm, context.input_directory);
      fp.output_directory = context.output_directory;
      const auto parts    = part_specifications(prm, context, fp.dim);
      const bool named =
        !structure::StructureParameters::part_names_from(prm).empty();
      if (fp.dim == 2)
        return std::make_unique<ImmersedStructure<2>>(parts,
                                                      named,
                                                      fp,
                                                      context);
      return std::make_unique<ImmersedStructure<3>>(parts, named, fp, context);
    }

    std::unique_ptr<Component>
    create_structure(dealii::ParameterHandler &prm, const SceneContext &context)
    {
      require(structure::StructureParameters::part_names_from(prm).empty(),
              "Structure/Parts: several parts are immersed parts: set "
              "Components = structure, fluid, coupling (the quasi-static "
              "solver takes one structure)");
      structure::StructureParameters sp;
      sp.parse_parameters(prm, context.input_directory);
      sp.output_directory = context.output_directory;
      if (sp.dimension() == 2)
        return std::make_unique<QuasiStaticStructure<2>>(sp, context);
      return std::make_unique<QuasiStaticStructure<3>>(sp, context);
    }

    std::unique_ptr<Component>
    create_fluid(dealii::ParameterHandler &prm, const SceneContext &context)
    {
      fluid::FluidParameters fp;
      fp.parse_parameters(prm, context.input_directory);
      fp.output_directory = context.output_directory;
      if (fp.dim == 2)
        return std::make_unique<Fluid<2>>(fp, context);
      return std::make_unique<Fluid<3>>(fp, context);
    }
  } // namespace

  const std::vector<ComponentKind> &
  component_kinds()
  {
    static const std::vector<ComponentKind> kinds{
      {"structure",
       "the heart-wall mechanics (subsection Structure): alone, quasi-static "
       "Newton-Krylov through the "
       "load levels; with coupling, the immersed part; 2D plane strain for the "
       "mesh sources rectangle, "
       "annulus, ring and disk",
       [](dealii::ParameterHandler                     &prm,
          const structure::StructureParameters::Layout &layout) {
         structure::StructureParameters::declare_parameters(prm, layout);
       },
       create_structure},
      {"fluid",
       "incompressible Navier-Stokes on a staggered Cartesian grid (subsection "
       "Fluid)",
       [](dealii::ParameterHandler &prm,
          const structure::StructureParameters::Layout &) {
         fluid::FluidParameters::declare_parameters(prm);
       },
       create_fluid},
      {"coupling",
       "the IFED coupling of the structure and the fluid (subsection Coupling; "
       "needs structure and fluid "
       "too): the structure moves with the fluid, its forces spread onto the "
       "grid, one explicit-midpoint "
       "step per fluid time step",
       [](dealii::ParameterHandler                     &prm,
          const structure::StructureParameters::Layout &layout) {
         coupling::CouplingParameters::declare_parameters(prm, layout.parts);
       },
       create_coupling}};
    return kinds;
  }

  void
  check_component_combination(const std::vector<std::string> &names)
  {
    const auto has = [&](const std::string &n) {
      return std::find(names.begin(), names.end(), n) != names.end();
    };
    require(!names.empty(), "Components: the scene names no component");
    require(!has("coupling") || (has("structure") && has("fluid")),
            "Components: coupling immerses the structure in the fluid and "
            "needs both: set Components = "
            "structure, fluid, coupling");
    // The quasi-static structure and the fluid have nothing to exchange
    // without the coupling: running both would be two unrelated solves.
    require(has("coupling") || !(has("structure") && has("fluid")),
            "Components = structure, fluid: the structure and the fluid run "
            "together only through the "
            "immersed coupling: set Components = structure, fluid, coupling");
  }

  std::vector<std::string>
  components_to_build(const std::vector<std::string> &names)
  {
    // the coupling owns the structure part and the fluid it couples
    if (std::find(names.begin(), names.end(), "coupling") != names.end())
      return {"coupling"};
    return names;
  }
} // namespace ifed
