// ifed-heart: the registered scene components (structure, fluid).
#include <deal.II/base/mpi.h>

#include <ifed/base/exceptions.h>
#include <ifed/fluid/fluid_parameters.h>
#include <ifed/fluid/navier_stokes.h>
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
      QuasiStaticStructure(const structure::StructureParameters &parameters, const SceneContext &context)
        : solver(parameters, context.comm, *context.log)
      {}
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
      Fluid(const fluid::FluidParameters &parameters, const SceneContext &context)
        : solver(parameters, context.comm, dealii::Utilities::MPI::this_mpi_process(context.comm) == 0 ?
                                             context.log->get_stream() :
                                             quiet)
      {}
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

    private:
      std::ostringstream        quiet; // ranks > 0 do not log
      fluid::NavierStokes<dim> solver;
      bool                      started = false;
    };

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
       "the heart-wall mechanics alone, quasi-static Newton-Krylov through the load levels "
       "(subsection Structure; 2D plane strain for Mesh/Source = rectangle or annulus)",
       [](dealii::ParameterHandler &prm, const std::vector<unsigned int> &ids) {
         structure::StructureParameters::declare_parameters(prm, ids);
       },
       create_structure},
      {"fluid",
       "incompressible Navier-Stokes on a staggered Cartesian grid (subsection Fluid)",
       [](dealii::ParameterHandler &prm, const std::vector<unsigned int> &) {
         fluid::FluidParameters::declare_parameters(prm);
       },
       create_fluid}};
    return kinds;
  }

  void
  check_component_combination(const std::vector<std::string> &names)
  {
    const auto has = [&](const std::string &n) { return std::find(names.begin(), names.end(), n) != names.end(); };
    require(!names.empty(), "Components: the scene names no component");
    // The quasi-static structure and the fluid have nothing to exchange
    // without the coupling: running both would be two unrelated solves.
    require(!(has("structure") && has("fluid")),
            "Components = structure, fluid: the structure and the fluid only run together through the "
            "immersed coupling, which this version does not have yet; run them as separate scenes");
  }
} // namespace ifed
