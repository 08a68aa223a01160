// ifed-heart: scene components, chosen by name in the .prm (after ASPECT's
// plugins, simpler): a registry of what a scene may build.
#ifndef ifed_scene_component_h
#define ifed_scene_component_h

#include <deal.II/base/conditional_ostream.h>
#include <deal.II/base/parameter_handler.h>

#include <ifed/base/summary.h>
#include <ifed/structure/structure_parameters.h>

#include <functional>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include <mpi.h>

namespace ifed
{
  class Component;

  /** What a component's factory gets. */
  struct SceneContext
  {
    MPI_Comm                    comm;
    dealii::ConditionalOStream *log; ///< rank 0 only
    std::string output_directory;    ///< the scene's Output directory
    std::string input_directory;     ///< the .prm file's folder
    /** The components built before this one, by kind name (null: not built
     * in this scene): how a component reaches what it needs. */
    std::function<Component *(const std::string &)> find = {};
  };

  /**
   * One part of a scene. The scene first constructs every component it
   * names (each parses and checks its own subsection, so that bad input
   * stops before any work), then calls setup() on each, then advance() on
   * every component that is not finished() until none is left, then
   * finish(); fill_summary() adds the component's keys to summary.json
   * (also after a failure, with what is known).
   */
  class Component
  {
  public:
    virtual ~Component() = default;

    virtual void
    setup() = 0;
    virtual bool
    finished() const = 0;
    /** One step of the component (a time step; the whole solve of a
     * quasi-static one). */
    virtual void
    advance() = 0;
    virtual void
    finish()
    {
    }
    virtual void
    fill_summary(Summary &summary) const = 0;
    /**
     * After a failure in advance(): the stage for summary.json's failed_in
     * and, in @p steps, the steps it completed; empty: the scene's own
     * ("time loop", its step count).
     */
    virtual std::string
    failure_stage(unsigned long long & /*steps*/) const
    {
      return "";
    }

    /** Whether save() and load() work (a scene with checkpoints needs every
     * component to). */
    virtual bool
    can_checkpoint() const
    {
      return false;
    }
    /** This rank's state after an advance(), in raw bytes. */
    virtual void
    save(std::ostream &) const
    {
    }
    /** Restore the state of save() after setup(): the advances that follow
     * repeat the original run's. */
    virtual void
    load(std::istream &)
    {
    }
  };

  /** A registered kind of component. */
  struct ComponentKind
  {
    std::string name;
    std::string description;
    /** Declare the component's subsection (the material ids and parts read
     * in a first pass: see StructureParameters::Layout). */
    std::function<void(dealii::ParameterHandler &,
                       const structure::StructureParameters::Layout &)>
      declare;
    /** Parse its subsection (throws InputError naming the parameter) and
     * construct it. */
    std::function<std::unique_ptr<Component>(dealii::ParameterHandler &,
                                             const SceneContext &)>
      create;
    /** The kinds this one needs named in the same scene, and why (the
     * refusal's words: "<name> <needs_reason>"). */
    std::vector<std::string> needs        = {};
    std::string              needs_reason = {};
    /** Whether it constructs what it needs itself (the coupling owns the
     * structure parts and the fluid): those kinds are then not built. */
    bool builds_needs = false;
  };

  /** The registered kinds, in the order a scene builds and advances them: a
   * new kind is one file in source/scene/components/ and one line in
   * component_kinds(). */
  const std::vector<ComponentKind> &
  component_kinds();

  /**
   * Refuse a set of component names that cannot run together (throws an
   * InputError naming Components and why).
   */
  void
  check_component_combination(const std::vector<std::string> &names);

  /** The kinds a scene constructs for the names it gives (without those a
   * named kind builds itself). */
  std::vector<std::string>
  components_to_build(const std::vector<std::string> &names);
} // namespace ifed

#endif
