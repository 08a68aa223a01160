// ifed-heart: the coupling component: the parts immersed in the fluid.
#include <deal.II/base/mpi.h>

#include <ifed/base/exceptions.h>
#include <ifed/coupling/immersed_scene.h>
#include <ifed/fluid/fluid_parameters.h>
#include <ifed/scene/component.h>
#include <ifed/structure/structure_parameters.h>

#include <sstream>

#include "../component_kinds.h"

namespace ifed
{
  namespace
  {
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
     * with the Structure/Parts @p names those of each Structure/<part>. */
    std::vector<coupling::PartSpecification>
    part_specifications(dealii::ParameterHandler       &prm,
                        const std::vector<std::string> &names,
                        const SceneContext             &context,
                        const unsigned int              fluid_dim)
    {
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
      const auto names = structure::StructureParameters::part_names_from(prm);
      const auto parts = part_specifications(prm, names, context, fp.dim);
      const bool named = !names.empty();
      if (fp.dim == 2)
        return std::make_unique<ImmersedStructure<2>>(parts,
                                                      named,
                                                      fp,
                                                      context);
      return std::make_unique<ImmersedStructure<3>>(parts, named, fp, context);
    }

  } // namespace

  ComponentKind
  coupling_component_kind()
  {
    return {
      "coupling",
      "the IFED coupling of the structure and the fluid (subsection Coupling; "
      "needs structure and fluid "
      "too): the structure moves with the fluid, its forces spread onto the "
      "grid, one explicit-midpoint "
      "step per fluid time step",
      [](dealii::ParameterHandler                     &prm,
         const structure::StructureParameters::Layout &layout) {
        coupling::CouplingParameters::declare_parameters(prm, layout.parts);
      },
      create_coupling,
      {"structure", "fluid"},
      "immerses the structure in the fluid and needs both",
      true};
  }
} // namespace ifed
