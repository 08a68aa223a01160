// ifed-heart: the immersed scene: the fluid, its parts and the time scheme.
#ifndef ifed_coupling_immersed_scene_h
#define ifed_coupling_immersed_scene_h

#include <deal.II/base/conditional_ostream.h>

#include <ifed/base/summary.h>
#include <ifed/coupling/coupling_parameters.h>
#include <ifed/coupling/coupling_scheme.h>
#include <ifed/fluid/fluid_parameters.h>
#include <ifed/fluid/nested_grids.h>
#include <ifed/structure/structure_parameters.h>

#include <iosfwd>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace ifed
{
  namespace coupling
  {
    /** What one immersed part is made of: its name, its structure and its
     * coupling. */
    struct PartSpecification
    {
      std::string                    name;
      structure::StructureParameters structure;
      CouplingParameters             coupling;
    };

    /**
     * The fluid with the parts immersed in it, advanced by a coupling scheme
     * (explicit midpoint). The scene owns the fluid and the time step; each
     * part its mesh, laws, kernel and coupling. With one part and no name
     * (@p named false) the files and summary keys are those of a single
     * structure (structure_series.csv, structure_*).
     */
    template <int dim>
    class ImmersedScene
    {
    public:
      ImmersedScene(const std::vector<PartSpecification> &parts,
                    const bool                            named,
                    const fluid::FluidParameters         &fluid_parameters,
                    MPI_Comm                              comm,
                    dealii::ConditionalOStream           &log);
      ~ImmersedScene();

      /** The time-step check, the parts' structures, the fluid, the parts'
       * coupling. */
      void
      setup();
      bool
      finished() const
      {
        return levels.finished();
      }
      /** One step of the scheme; a failure keeps every part's series. */
      void
      advance();
      void
      finish();
      void
      fill_summary(Summary &summary) const;
      /** This rank's state after a step in raw bytes (the fluid's, then each
       * part's, tagged by name when named). */
      void
      save_state(std::ostream &out) const;
      /** Restore the state of save_state() after setup(). */
      void
      load_state(std::istream &in);

    private:
      /** Run @p f; in a scene of named parts an InputError it throws is
       * rethrown as "Structure/<@p name>: ..." (unless it names the part). */
      template <typename F>
      void
      naming_the_part(const std::string &name, const F &f) const;
      /** Refuse parts whose reference meshes overlap (a node of one strictly
       * inside a cell of another). */
      void
      check_parts_disjoint() const;
      /** The summary key of the part @p p for its key @p key. */
      std::string
      part_key(const ImmersedPart<dim> &p, const std::string &key) const;

      const bool                           named;
      const fluid::FluidParameters         fp;
      const MPI_Comm                       comm;
      std::ostringstream                   quiet;
      fluid::NestedGrids<dim>              levels;
      typename CouplingScheme<dim>::Parts  parts;
      std::unique_ptr<CouplingScheme<dim>> scheme;
    };
  } // namespace coupling
} // namespace ifed

#endif
