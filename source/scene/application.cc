// ifed-heart: command line, scene set-up and dispatch to the components.
#include <deal.II/base/conditional_ostream.h>
#include <deal.II/base/exceptions.h>
#include <deal.II/base/mpi.h>
#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/timer.h>
#include <deal.II/base/utilities.h>

#include <ifed/base/exceptions.h>
#include <ifed/base/summary.h>
#include <ifed/scene/application.h>
#include <ifed/scene/component.h>
#include <ifed/structure/structure_parameters.h>

#include <sys/stat.h>

#include <algorithm>
#include <fstream>
#include <iostream>
#include <sstream>

namespace ifed
{
  namespace
  {
    const char *version = "ifed-heart 0.1 (deal.II " DEAL_II_PACKAGE_VERSION ")";

    void
    declare_scene_parameters(dealii::ParameterHandler        &prm,
                             const std::vector<unsigned int> &material_ids)
    {
      std::string names, doc;
      for (const auto &kind : component_kinds())
        {
          names += (names.empty() ? "" : "|") + kind.name;
          doc += " " + kind.name + ": " + kind.description + ";";
        }
      prm.declare_entry("Components",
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
                        "'summary_key: reference: tolerance; ...'. The run "
                        "reports PASS or FAIL for each and exits with status "
                        "2 when one fails.");
      prm.leave_subsection();
      for (const auto &kind : component_kinds())
        kind.declare(prm, material_ids);
    }

    std::string
    directory_of(const std::string &file)
    {
      const auto slash = file.find_last_of('/');
      return slash == std::string::npos ? std::string(".") :
                                          file.substr(0, slash);
    }

    void
    make_directory(const std::string &dir)
    {
      std::string partial;
      std::istringstream in(dir);
      std::string        piece;
      if (!dir.empty() && dir[0] == '/')
        partial = "/";
      while (std::getline(in, piece, '/'))
        {
          if (piece.empty())
            continue;
          partial += piece + "/";
          mkdir(partial.c_str(), 0755);
        }
      struct stat st;
      require(stat(dir.c_str(), &st) == 0 && S_ISDIR(st.st_mode),
              "Output directory: cannot create <" + dir + ">");
    }

    /** Parse @p file into @p prm (fresh) after declaring everything. */
    void
    parse_scene(const std::string &file, dealii::ParameterHandler &prm)
    {
      require(std::ifstream(file).good(),
              "cannot open parameter file <" + file + ">");
      // First pass: which material ids are there? Unknown subsections are
      // skipped here; the second pass is strict.
      std::vector<unsigned int> ids{0};
      {
        dealii::ParameterHandler pre;
        declare_scene_parameters(pre, ids);
        try
          {
            pre.parse_input(file, "", true);
            ids = structure::StructureParameters::material_ids_from(pre);
          }
        catch (const InputError &)
          {
            throw;
          }
        catch (...)
          {
            // The strict pass below reports the error properly.
          }
      }
      declare_scene_parameters(prm, ids);
      try
        {
          prm.parse_input(file, "", false);
        }
      catch (const dealii::ExceptionBase &e)
        {
          std::ostringstream s;
          e.print_info(s);
          std::string msg = s.str();
          while (!msg.empty() && (msg.back() == '\n' || msg.back() == ' '))
            msg.pop_back();
          const auto b = msg.find_first_not_of(" \n");
          throw InputError("in parameter file <" + file + ">: " +
                           (b == std::string::npos ? msg : msg.substr(b)));
        }
    }
  } // namespace

  void
  print_parameters(std::ostream &out, const std::string &format)
  {
    dealii::ParameterHandler prm;
    declare_scene_parameters(prm, {0});
    prm.print_parameters(out,
                         format == "json" ? dealii::ParameterHandler::JSON :
                                            dealii::ParameterHandler::PRM);
  }

  void
  run_scene(const std::string &file,
            const MPI_Comm     comm,
            std::string       &report,
            bool              &checks_passed)
  {
    dealii::Timer              wall;
    const unsigned int         rank = dealii::Utilities::MPI::this_mpi_process(comm);
    dealii::ConditionalOStream log(std::cout, rank == 0);
    dealii::ParameterHandler   prm;
    parse_scene(file, prm);

    const std::string out_dir = prm.get("Output directory");
    require(!out_dir.empty(), "Output directory is empty");
    if (!prm.get_bool("Overwrite output"))
      require(!std::ifstream(out_dir + "/summary.json").good(),
              "Output directory <" + out_dir +
                "> holds the results of an earlier run (summary.json); "
                "choose another folder or set Overwrite output = true");
    int dir_ok = 1;
    if (rank == 0)
      {
        try
          {
            make_directory(out_dir);
          }
        catch (...)
          {
            dir_ok = 0;
          }
      }
    require(dealii::Utilities::MPI::min(dir_ok, comm) == 1,
            "Output directory: cannot create <" + out_dir + ">");

    prm.enter_subsection("Verification");
    const std::vector<Check> checks =
      parse_checks(prm.get("Checks"), "Verification/Checks");
    prm.leave_subsection();

    const std::string              components = prm.get("Components");
    const std::vector<std::string> selected =
      dealii::Utilities::split_string_list(components);
    Summary           summary;
    summary.set("scene", file.substr(file.find_last_of('/') + 1));
    summary.set("mpi_ranks",
                double(dealii::Utilities::MPI::n_mpi_processes(comm)));

    log << version << "\nScene " << file << ": components " << components
        << ", " << dealii::Utilities::MPI::n_mpi_processes(comm)
        << " MPI rank(s), output in " << out_dir << "/\n";
    if (rank == 0)
      {
        std::ofstream used(out_dir + "/used_parameters.prm");
        prm.print_parameters(used, dealii::ParameterHandler::ShortPRM);
      }

    // Every component is constructed (its parameters parsed and checked)
    // before any of them runs, so that a bad Fluid subsection does not stop
    // a scene after a long structure solve.
    std::vector<std::string> names;
    for (const auto &kind : component_kinds())
      if (std::find(selected.begin(), selected.end(), kind.name) != selected.end())
        names.push_back(kind.name);
    check_component_combination(names);
    names = components_to_build(names);
    const SceneContext                      context{comm, &log, out_dir, directory_of(file)};
    std::vector<std::unique_ptr<Component>> parts;
    for (const auto &kind : component_kinds())
      if (std::find(names.begin(), names.end(), kind.name) != names.end())
        parts.push_back(kind.create(prm, context));

    // The scene's loop: every component that is not finished advances.
    try
      {
        for (auto &c : parts)
          c->setup();
        bool running = true;
        while (running)
          {
            running = false;
            for (auto &c : parts)
              if (!c->finished())
                {
                  c->advance();
                  running = true;
                }
          }
        for (auto &c : parts)
          c->finish();
      }
    catch (...)
      {
        // A component that stops keeps what is known: summary.json with
        // status failed (a failure while summarising must not hide the
        // original error).
        for (auto &c : parts)
          try
            {
              c->fill_summary(summary);
            }
          catch (...)
            {
            }
        summary.set("status", "failed");
        summary.set("wall_seconds", wall.wall_time());
        if (rank == 0)
          summary.write(out_dir);
        throw;
      }
    for (auto &c : parts)
      c->fill_summary(summary);

    summary.set("wall_seconds", wall.wall_time());
    std::string log_text;
    report = evaluate_checks(checks, summary, checks_passed, log_text);
    summary.set("status", checks_passed ? "ok" : "checks_failed");
    if (rank == 0)
      {
        summary.write(out_dir);
        write_file_atomically(out_dir + "/checks.txt", report);
      }
    log << log_text << "Wall time " << wall.wall_time() << " s\n";
  }

  int
  ifed_main(int argc, char **argv)
  {
    dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
    const MPI_Comm     comm = MPI_COMM_WORLD;
    const bool         root = dealii::Utilities::MPI::this_mpi_process(comm) == 0;
    std::vector<std::string> args(argv + 1, argv + argc);
    const std::string usage =
      std::string("Usage: ifed [options] scene.prm\n"
                  "       mpirun -np N ifed scene.prm\n\n"
                  "Runs the scene described by the parameter file. Options:\n"
                  "  -h, --help                 this text\n"
                  "  -v, --version              the version\n"
                  "  --print-parameters [json]  every parameter with its default,\n"
                  "                             allowed values, unit and documentation\n\n"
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
    if (args[0].size() > 1 && args[0][0] == '-')
      {
        if (root)
          std::cerr << "ifed: unknown option <" << args[0] << ">\n" << usage;
        return 1;
      }
    try
      {
        std::string report;
        bool        passed = true;
        run_scene(args[0], comm, report, passed);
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
