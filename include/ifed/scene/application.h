// ifed-heart: the command line application (shared by ifed and the tests).
#ifndef ifed_scene_application_h
#define ifed_scene_application_h

#include <string>
#include <vector>

#include <mpi.h>

namespace ifed
{
  /** Declares every parameter of a scene (material ids: 0) and prints it. */
  void
  print_parameters(std::ostream &out, const std::string &format);

  /**
   * Run the scene in @p parameter_file. Returns normally when the scene ran
   * (its checks may have failed: see @p checks_passed); throws InputError or
   * another std::exception on bad input. @p report receives the
   * deterministic check lines. With @p resume_directory, continue the run
   * whose output (and checkpoint) is there, from its used_parameters.prm.
   */
  void
  run_scene(const std::string &parameter_file,
            const MPI_Comm     comm,
            std::string       &report,
            bool              &checks_passed,
            const std::string &resume_directory = "");

  /** main() of ifed: options, running, error messages; returns exit code. */
  int
  ifed_main(int argc, char **argv);
} // namespace ifed

#endif
