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

    std::unique_ptr<Component>
    create_coupling(dealii::ParameterHandler &prm, const SceneContext &context)
    {
      structure::StructureParameters sp;
      sp.parse_parameters(prm, context.input_directory);
      sp.output_directory = context.output_directory;
      fluid::FluidParameters fp;
      fp.parse_parameters(prm, context.input_directory);
      fp.output_directory = context.output_directory;
      coupling::CouplingParameters cp;
      cp.parse_parameters(prm);
      require(sp.dimension() == fp.dim,
              "Components = structure, fluid, coupling: a " +
                std::to_string(sp.dimension()) +
                "D structure (Structure/Mesh/Source = " + sp.mesh_source +
                ") cannot be immersed in a " + std::to_string(fp.dim) +
                "D fluid (Fluid/Dimension = " + std::to_string(fp.dim) + ")");
      const std::vector<coupling::PartSpecification> parts{
        {"structure", sp, cp}};
      if (fp.dim == 2)
        return std::make_unique<ImmersedStructure<2>>(parts,
                                                      false,
                                                      fp,
                                                      context);
      return std::make_unique<ImmersedStructure<3>>(parts, false, fp, context);
    }

    std::unique_ptr<Component>
    create_structure(dealii::ParameterHandler &prm, const SceneContext &context)
    {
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
       [](dealii::ParameterHandler &prm, const std::vector<unsigned int> &ids) {
         structure::StructureParameters::declare_parameters(prm, ids);
       },
       create_structure},
      {"fluid",
       "incompressible Navier-Stokes on a staggered Cartesian grid (subsection "
       "Fluid)",
       [](dealii::ParameterHandler &prm, const std::vector<unsigned int> &) {
         fluid::FluidParameters::declare_parameters(prm);
       },
       create_fluid},
      {"coupling",
       "the IFED coupling of the structure and the fluid (subsection Coupling; "
       "needs structure and fluid "
       "too): the structure moves with the fluid, its forces spread onto the "
       "grid, one explicit-midpoint "
       "step per fluid time step",
       [](dealii::ParameterHandler &prm, const std::vector<unsigned int> &) {
         coupling::CouplingParameters::declare_parameters(prm);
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
