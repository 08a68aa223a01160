// ifed-heart: the quasi-static structure component.
#include <deal.II/base/mpi.h>

#include <ifed/base/exceptions.h>
#include <ifed/scene/component.h>
#include <ifed/structure/quasi_static_solver.h>
#include <ifed/structure/structure_parameters.h>

#include <sstream>

#include "../component_kinds.h"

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

  } // namespace

  ComponentKind
  structure_component_kind()
  {
    return {
      "structure",
      "the heart-wall mechanics (subsection Structure): alone, quasi-static "
      "Newton-Krylov through the "
      "load levels; with coupling, the immersed part; 2D plane strain for the "
      "mesh sources rectangle, "
      "annulus, ring and disk",
      [](dealii::ParameterHandler                     &prm,
         const structure::StructureParameters::Layout &layout) {
        structure::StructureParameters::declare_parameters(prm, layout);
      },
      create_structure};
  }
} // namespace ifed
