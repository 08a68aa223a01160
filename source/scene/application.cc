// ifed-heart: the command line, the declaration of a scene's parameters and
// run_scene().
#include <deal.II/base/exceptions.h>

#include <deal.II/base/mpi.h>
#include <deal.II/base/parameter_handler.h>

#include <ifed/base/exceptions.h>
#include <ifed/base/summary.h>
#include <ifed/scene/application.h>
#include <ifed/scene/component.h>

#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "scene_run.h"

namespace ifed
{
  namespace internal
  {
    const char *version =
      "ifed-heart 0.1 (deal.II " DEAL_II_PACKAGE_VERSION ")";

    void
    declare_scene_parameters(
      dealii::ParameterHandler                     &prm,
      const structure::StructureParameters::Layout &layout)
    {
      std::string names, doc;
      for (const auto &kind : component_kinds())
        {
          names += (names.empty() ? "" : "|") + kind.name;
          doc += " " + kind.name + ": " + kind.description + ";";
        }
      prm.declare_entry(
        "Components",
        "structure",
        dealii::Patterns::MultipleSelection(names),
        "The components this scene builds; nothing else is constructed." + doc +
          " The circulation components come in a later release.");
      prm.declare_entry("Output directory",
                        "output",
                        dealii::Patterns::Anything(),
                        "Folder for summary.json, CSV series and VTU output; "
                        "relative to the working directory.");
      prm.declare_entry("Overwrite output",
                        "false",
                        dealii::Patterns::Bool(),
                        "A run refuses to write into a folder that holds an "
                        "earlier run's summary.json unless this is true.");
      prm.enter_subsection("Verification");
      prm.declare_entry("Checks",
                        "",
                        dealii::Patterns::Anything(),
                        "Reference values this scene must reproduce, "
                        "'summary_key: reference: tolerance; ...'; a "
                        "tolerance 'x%' is x percent of |reference|. The run "
                        "reports PASS or FAIL for each and exits with status "
                        "2 when one fails.");
      prm.declare_entry("Regression pins",
                        "",
                        dealii::Patterns::Anything(),
                        "Values of the scene's own earlier runs it must keep, "
                        "in the form of Checks "
                        "(reported as 'pin' lines after the checks, and "
                        "failing the run the same way): "
                        "for quantities without an independent reference, and "
                        "for small ones that the "
                        "golden files' absolute floor of 1e-6 would not see.");
      prm.leave_subsection();
      prm.enter_subsection("Checkpoint");
      prm.declare_entry(
        "Interval steps",
        "0",
        dealii::Patterns::Integer(0),
        "Write a checkpoint (<Output directory>/checkpoint/) every this many "
        "steps; 0: "
        "never. 'ifed --resume <Output directory>' continues the run from it, "
        "bit for bit "
        "as if it had not stopped, on the same number of ranks. Fluid scenes.");
      prm.declare_entry("Interval wall seconds",
                        "0",
                        dealii::Patterns::Double(0),
                        "Also write one whenever this much wall time has "
                        "passed since the last; 0: never.");
      prm.declare_entry("Stop on signal",
                        "true",
                        dealii::Patterns::Bool(),
                        "SIGTERM or SIGINT (a batch system's notice, Ctrl-C) "
                        "finishes the step, writes a "
                        "checkpoint and stops cleanly (exit status 0, "
                        "summary.json status 'stopped'), in "
                        "scenes whose components can checkpoint; false: the "
                        "signal ends the run at once.");
      prm.declare_entry("Kill after step",
                        "0",
                        dealii::Patterns::Integer(0),
                        "For the restart tests: every rank kills itself "
                        "(SIGKILL, as kill -9) after this "
                        "step; 0: never. A resumed run ignores it.");
      prm.leave_subsection();
      for (const auto &kind : component_kinds())
        kind.declare(prm, layout);
    }
  } // namespace internal

  using namespace internal;

  void
  print_parameters(std::ostream &out, const std::string &format)
  {
    dealii::ParameterHandler prm;
    declare_scene_parameters(prm, structure::StructureParameters::Layout());
    prm.print_parameters(out,
                         format == "json" ? dealii::ParameterHandler::JSON
                                          : dealii::ParameterHandler::PRM);
  }

  void
  run_scene(const std::string &scene_file,
            const MPI_Comm     comm,
            std::string       &report,
            bool              &checks_passed,
            const std::string &resume_directory)
  {
    SceneRun run(scene_file, comm, resume_directory);
    run.read_scene();
    run.build_components();
    run.setup_checkpoints();
    run.run_components();
    run.report_results(report, checks_passed);
  }

  int
  ifed_main(int argc, char **argv)
  {
    dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
    const MPI_Comm                           comm = MPI_COMM_WORLD;
    const bool root = dealii::Utilities::MPI::this_mpi_process(comm) == 0;
    std::vector<std::string> args(argv + 1, argv + argc);
    const std::string        usage = std::string(
      "Usage: ifed [options] scene.prm\n"
             "       mpirun -np N ifed scene.prm\n\n"
             "Runs the scene described by the parameter file. Options:\n"
             "  -h, --help                 this text\n"
             "  -v, --version              the version\n"
             "  --print-parameters [json]  every parameter with its default,\n"
             "                             allowed values, unit and documentation\n"
             "  --resume <output dir>      continue the run whose checkpoint is "
             "there\n"
             "                             (Checkpoint/Interval steps), same ranks\n"
             "  --statistics <series.csv> <from time> [column ...]\n"
             "                             midrange, amplitude and frequency of the\n"
             "                             columns over t >= from (as "
             "Coupling/Averages\n"
             "                             from), for a series already written\n\n"
             "Scenes are in parameters/; output goes to the scene's\n"
             "'Output directory' (summary.json, CSV series, VTU/PVD).\n");
    if (args.empty())
      {
        if (root)
          std::cerr << usage;
        return 1;
      }
    if (args[0] == "-h" || args[0] == "--help")
      {
        if (root)
          std::cout << usage;
        return 0;
      }
    if (args[0] == "-v" || args[0] == "--version")
      {
        if (root)
          std::cout << version << "\n";
        return 0;
      }
    if (args[0] == "--print-parameters")
      {
        if (root)
          print_parameters(std::cout, args.size() > 1 ? args[1] : "prm");
        return 0;
      }
    if (args[0] == "--statistics")
      {
        try
          {
            require(args.size() >= 3,
                    "--statistics needs a series and a start time");
            char        *end  = nullptr;
            const double from = std::strtod(args[2].c_str(), &end);
            require(end != args[2].c_str() && *end == '\0',
                    "--statistics: <" + args[2] + "> is not a time");
            if (root)
              write_series_statistics(args[1],
                                      from,
                                      std::vector<std::string>(args.begin() + 3,
                                                               args.end()),
                                      std::cout);
            return 0;
          }
        catch (const std::exception &e)
          {
            if (root)
              std::cerr << "ifed: error: " << e.what() << std::endl;
            return 1;
          }
      }
    std::string resume;
    if (args[0] == "--resume")
      {
        if (args.size() != 2)
          {
            if (root)
              std::cerr
                << "ifed: --resume needs the output directory of the run\n"
                << usage;
            return 1;
          }
        resume = args[1];
        while (resume.size() > 1 && resume.back() == '/')
          resume.pop_back();
      }
    else if (args[0].size() > 1 && args[0][0] == '-')
      {
        if (root)
          std::cerr << "ifed: unknown option <" << args[0] << ">\n" << usage;
        return 1;
      }
    try
      {
        std::string report;
        bool        passed = true;
        run_scene(resume.empty() ? args[0] : "", comm, report, passed, resume);
        if (root && !report.empty())
          std::cout << report;
        return passed ? 0 : 2;
      }
    catch (const std::exception &e)
      {
        if (root)
          std::cerr << "ifed: error: " << e.what() << std::endl;
        return 1;
      }
  }
} // namespace ifed
