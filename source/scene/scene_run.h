// ifed-heart: one run of a scene, the phases of run_scene() (not installed).
#ifndef ifed_scene_scene_run_h
#define ifed_scene_scene_run_h

#include <deal.II/base/conditional_ostream.h>
#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/timer.h>

#include <ifed/base/summary.h>
#include <ifed/scene/checkpoint.h>
#include <ifed/scene/component.h>

#include <memory>
#include <string>
#include <vector>

#include <mpi.h>

namespace ifed
{
  namespace internal
  {
    /** The version line of ifed (defined in application.cc). */
    extern const char *version;

    /** Declares every parameter of a scene with the material ids and parts
     * of @p layout (defined in application.cc). */
    void
    declare_scene_parameters(
      dealii::ParameterHandler                     &prm,
      const structure::StructureParameters::Layout &layout);

    /**
     * One run of a scene: the phases of run_scene(), in the order it calls
     * them, and the state they share (declared in the order the phases set
     * it, so that the components go before the context and the log they use).
     */
    class SceneRun
    {
    public:
      SceneRun(const std::string &scene_file,
               const MPI_Comm     comm,
               const std::string &resume_directory);
      /** The parameters (a resumed run's from its first run), the Output
       * directory and the checks. */
      void
      read_scene();
      /** summary.json's first keys, the log's header, used_parameters.prm and
       * the components. */
      void
      build_components();
      /** The Checkpoint subsection and its checks; the signal handlers. */
      void
      setup_checkpoints();
      /**
       * Every component's setup, the checkpoint read when resuming, the time
       * loop and every component's finish; after a failure, summary.json with
       * status failed and the error rethrown.
       */
      void
      run_components();
      /** summary.json, checks.txt and @p report of the checks. */
      void
      report_results(std::string &report, bool &checks_passed);

    private:
      /** The scene's loop: every component that is not finished advances. */
      void
      run_time_loop();
      /** What the checkpoints cost (rank 0's clock: writing ends with a
       * barrier). */
      void
      fill_checkpoint_summary();
      /** summary.json's keys of a failure (in a catch block). */
      void
      fill_failure_summary();

      const MPI_Comm                          comm;
      const std::string                      &resume_directory;
      dealii::Timer                           wall;
      const unsigned int                      rank;
      const unsigned int                      n_ranks;
      dealii::ConditionalOStream              log;
      dealii::ParameterHandler                prm;
      const bool                              resuming;
      const std::string                       file;
      CheckpointInfo                          resumed;
      std::string                             out_dir;
      std::vector<Check>                      checks;
      std::string                             components;
      Summary                                 summary;
      std::string                             scene_directory;
      SceneContext                            context;
      std::vector<std::unique_ptr<Component>> parts;
      unsigned long long                      interval_steps   = 0;
      double                                  interval_seconds = 0;
      unsigned long long                      kill_after       = 0;
      bool                                    checkpointable   = true;
      CheckpointInfo                          info;
      bool                                    stopped             = false;
      unsigned int                            checkpoints_written = 0;
      double                                  checkpoint_seconds  = 0;
      std::size_t                             checkpoint_bytes    = 0;
      // the stage a failure happened in, for summary.json: setup, or the last
      // completed step
      std::string        stage = "setup";
      unsigned long long step  = 0;
    };
  } // namespace internal
} // namespace ifed

#endif
