// ifed-heart: the fluid component (Navier-Stokes alone).
#include <deal.II/base/mpi.h>

#include <ifed/base/exceptions.h>
#include <ifed/fluid/fluid_parameters.h>
#include <ifed/fluid/nested_grids.h>
#include <ifed/scene/component.h>
#include <ifed/structure/structure_parameters.h>

#include <sstream>

#include "../component_kinds.h"

namespace ifed
{
  namespace
  {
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

  ComponentKind
  fluid_component_kind()
  {
    return {
      "fluid",
      "incompressible Navier-Stokes on a staggered Cartesian grid (subsection "
      "Fluid)",
      [](dealii::ParameterHandler                     &prm,
         const structure::StructureParameters::Layout &layout) {
        (void)layout;
        fluid::FluidParameters::declare_parameters(prm);
      },
      create_fluid};
  }
} // namespace ifed
