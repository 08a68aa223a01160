// ifed-heart: one run of a scene: its parameters, output directory and
// checks, its components, checkpoints, time loop and summary.
#include <deal.II/base/exceptions.h>

#include "scene_run.h"

#include <deal.II/base/conditional_ostream.h>
#include <deal.II/base/mpi.h>
#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/timer.h>
#include <deal.II/base/utilities.h>

#include <ifed/base/binary_io.h>
#include <ifed/base/exceptions.h>
#include <ifed/base/strings.h>
#include <ifed/base/summary.h>
#include <ifed/scene/checkpoint.h>
#include <ifed/scene/component.h>
#include <ifed/structure/structure_parameters.h>

#include <algorithm>
#include <cctype>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>

#include <sys/stat.h>

namespace ifed
{
  using namespace internal;

  namespace
  {
    /** The message of the exception being handled (inside a catch block). */
    std::string
    current_error_message()
    {
      try
        {
          throw;
        }
      catch (const std::exception &e)
        {
          return e.what();
        }
      catch (...)
        {
          return "unknown error";
        }
    }

    /** Set by SIGTERM and SIGINT: the scene stops after the step with a
     * checkpoint. */
    volatile std::sig_atomic_t stop_requested = 0;

    extern "C" void
    request_stop(int)
    {
      stop_requested = 1;
    }

    /**
     * A fingerprint of the scene's parameters without the ones a resumed
     * run may change (where it writes, the kill of the restart tests).
     */
    std::uint64_t
    scene_fingerprint(dealii::ParameterHandler &prm)
    {
      const std::string out       = prm.get("Output directory"),
                        overwrite = prm.get("Overwrite output");
      prm.enter_subsection("Checkpoint");
      const std::string kill = prm.get("Kill after step");
      prm.set("Kill after step", "0");
      prm.leave_subsection();
      prm.set("Output directory", "");
      prm.set("Overwrite output", "false");
      std::ostringstream text;
      prm.print_parameters(text, dealii::ParameterHandler::ShortPRM);
      prm.set("Output directory", out);
      prm.set("Overwrite output", overwrite);
      prm.enter_subsection("Checkpoint");
      prm.set("Kill after step", kill);
      prm.leave_subsection();
      const std::string t = text.str();
      return binary::fnv1a(t.data(), t.size());
    }

    std::string
    directory_of(const std::string &file)
    {
      const auto slash = file.find_last_of('/');
      return slash == std::string::npos ? std::string(".")
                                        : file.substr(0, slash);
    }

    void
    make_directory(const std::string &dir)
    {
      std::string        partial;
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

    /**
     * A scene file with its include lines replaced by the included files,
     * whose relative paths are taken from the including file's folder (deal.II
     * takes them from the working directory), and the file and line each
     * line came from.
     */
    struct SceneText
    {
      std::string                                       text;
      std::vector<std::pair<std::string, unsigned int>> origin;
    };

    void
    flatten(const std::string &file,
            SceneText         &out,
            const unsigned int depth = 0)
    {
      require(depth < 16,
              "parameter file <" + file +
                ">: includes nested 16 deep (does a file include itself?)");
      std::ifstream in(file);
      require(in.good(), "cannot open parameter file <" + file + ">");
      const std::string::size_type slash = file.rfind('/');
      const std::string            folder =
        slash == std::string::npos ? "" : file.substr(0, slash + 1);
      std::string line;
      for (unsigned int n = 1; std::getline(in, line); ++n)
        {
          const std::string t = trim(line.substr(0, line.find('#')));
          if ((t.rfind("include", 0) == 0 || t.rfind("INCLUDE", 0) == 0) &&
              t.size() > 7 && std::isspace(static_cast<unsigned char>(t[7])))
            {
              std::string name = trim(t.substr(7));
              if (!name.empty() && name[0] != '/')
                name = folder + name;
              require(std::ifstream(name).good(),
                      "parameter file <" + file + ">, line " +
                        std::to_string(n) +
                        ": cannot open the included file <" + name + ">");
              flatten(name, out, depth + 1);
              continue;
            }
          out.text += line + "\n";
          out.origin.emplace_back(file, n);
        }
    }

    /** deal.II's "Line <k> of file <f>" in @p message with the file and line
     * that line came from. */
    std::string
    with_origin(std::string message, const SceneText &scene)
    {
      const std::string key = "Line <";
      const auto        a   = message.find(key);
      if (a == std::string::npos)
        return message;
      // "Line <k> of file <f>: ..." (deal.II 9.4 leaves the file's bracket
      // open)
      const auto b = message.find('>', a);
      const auto f = message.find("of file <", b);
      if (b == std::string::npos || f == std::string::npos)
        return message;
      const auto c = std::min(message.find('>', f), message.find(": ", f));
      if (c == std::string::npos)
        return message;
      const unsigned long k =
        std::strtoul(message.substr(a + key.size(), b - a - key.size()).c_str(),
                     nullptr,
                     10);
      if (k == 0 || k > scene.origin.size())
        return message;
      const auto &o = scene.origin[k - 1];
      return message.substr(0, a) + "Line <" + std::to_string(o.second) +
             "> of file <" + o.first + ">" +
             message.substr(message[c] == '>' ? c + 1 : c);
    }

    /** Parse @p file into @p prm (fresh) after declaring everything. */
    void
    parse_scene(const std::string &file, dealii::ParameterHandler &prm)
    {
      SceneText scene;
      flatten(file, scene);
      // First passes: which parts and material ids are there? Unknown
      // subsections are skipped here; the last pass is strict.
      using Structure = structure::StructureParameters;
      Structure::Layout layout;
      const auto        first_pass = [&](const auto &read) {
        dealii::ParameterHandler pre;
        declare_scene_parameters(pre, layout);
        try
          {
            std::istringstream text(scene.text);
            pre.parse_input(text, file, "", true);
            read(pre);
          }
        catch (const InputError &)
          {
            throw;
          }
        catch (...)
          {
            // The strict pass below reports the error properly.
          }
      };
      first_pass([&](dealii::ParameterHandler &pre) {
        layout.material_ids = Structure::material_ids_from(pre);
        layout.parts        = Structure::part_names_from(pre);
      });
      if (!layout.parts.empty())
        first_pass([&](dealii::ParameterHandler &pre) {
          for (const auto &part : layout.parts)
            layout.part_material_ids.push_back(
              Structure::material_ids_from(pre, part));
        });
      declare_scene_parameters(prm, layout);
      try
        {
          std::istringstream text(scene.text);
          prm.parse_input(text, file, "", false);
        }
      catch (const dealii::ExceptionBase &e)
        {
          std::ostringstream s;
          e.print_info(s);
          std::string msg = s.str();
          while (!msg.empty() && (msg.back() == '\n' || msg.back() == ' '))
            msg.pop_back();
          const auto b = msg.find_first_not_of(" \n");
          throw InputError(
            "in parameter file <" + file + ">: " +
            with_origin(b == std::string::npos ? msg : msg.substr(b), scene));
        }
    }

    /** A checkpoint to resume from must be of as many ranks, next to its
     * used_parameters.prm. */
    void
    check_resumable(const CheckpointInfo &resumed,
                    const std::string    &resume_directory,
                    const std::string    &file,
                    const unsigned int    n_ranks)
    {
      require(resumed.ranks == n_ranks,
              "--resume " + resume_directory +
                ": the checkpoint was written by " +
                std::to_string(resumed.ranks) +
                " ranks; resume with mpirun -np " +
                std::to_string(resumed.ranks));
      require(std::ifstream(file).good(),
              "--resume " + resume_directory + ": " + file + " is missing");
    }

    /** The Output directory, checked and created (by rank 0), without an
     * earlier run's verdict. */
    std::string
    prepare_output_directory(const dealii::ParameterHandler &prm,
                             const bool                      resuming,
                             const unsigned int              rank,
                             const MPI_Comm                  comm)
    {
      const std::string out_dir = prm.get("Output directory");
      require(!out_dir.empty(), "Output directory is empty");
      if (!prm.get_bool("Overwrite output") && !resuming)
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
      // a new run over an earlier one's folder: that run's verdict goes
      // first, so that a run stopped by bad input leaves no summary that is
      // not its own
      if (rank == 0 && !resuming)
        {
          std::remove((out_dir + "/summary.json").c_str());
          std::remove((out_dir + "/checks.txt").c_str());
        }
      return out_dir;
    }

    /** Verification/Checks and its Regression pins. */
    std::vector<Check>
    read_checks(dealii::ParameterHandler &prm)
    {
      prm.enter_subsection("Verification");
      std::vector<Check> checks =
        parse_checks(prm.get("Checks"), "Verification/Checks");
      for (Check &c : parse_checks(prm.get("Regression pins"),
                                   "Verification/Regression pins"))
        {
          c.pin = true;
          checks.push_back(c);
        }
      prm.leave_subsection();
      return checks;
    }
  } // namespace

  namespace internal
  {
    SceneRun::SceneRun(const std::string &scene_file,
                       const MPI_Comm     comm,
                       const std::string &resume_directory)
        : comm(comm)
        , resume_directory(resume_directory)
        , rank(dealii::Utilities::MPI::this_mpi_process(comm))
        , n_ranks(dealii::Utilities::MPI::n_mpi_processes(comm))
        , log(std::cout, rank == 0)
        , resuming(!resume_directory.empty())
        // a resumed run reads the parameters its first run wrote, and writes
        // where it did
        , file(resuming ? resume_directory + "/used_parameters.prm"
                        : scene_file)
    {
    }

    void
    SceneRun::read_scene()
    {
      if (resuming)
        {
          resumed = read_checkpoint_info(resume_directory);
          check_resumable(resumed, resume_directory, file, n_ranks);
        }
      parse_scene(file, prm);
      if (resuming)
        prm.set("Output directory", resume_directory);

      out_dir = prepare_output_directory(prm, resuming, rank, comm);

      checks = read_checks(prm);
    }

    void
    SceneRun::build_components()
    {
      components = prm.get("Components");
      const std::vector<std::string> selected =
        dealii::Utilities::split_string_list(components);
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
        if (std::find(selected.begin(), selected.end(), kind.name) !=
            selected.end())
          names.push_back(kind.name);
      check_component_combination(names);
      names           = components_to_build(names);
      scene_directory = resuming ? resumed.scene_directory : directory_of(file);
      context         = SceneContext{comm, &log, out_dir, scene_directory};
      std::vector<std::string> built;
      context.find = [this, &built](const std::string &name) -> Component * {
        const auto k = std::find(built.begin(), built.end(), name);
        return k == built.end() ? nullptr : parts[k - built.begin()].get();
      };
      for (const auto &kind : component_kinds())
        if (std::find(names.begin(), names.end(), kind.name) != names.end())
          {
            parts.push_back(kind.create(prm, context));
            built.push_back(kind.name);
          }
      context.find = {};
    }

    void
    SceneRun::setup_checkpoints()
    {
      // Checkpoints: every component must be able to write one
      prm.enter_subsection("Checkpoint");
      interval_steps   = prm.get_integer("Interval steps");
      interval_seconds = prm.get_double("Interval wall seconds");
      kill_after       = resuming ? 0 : prm.get_integer("Kill after step");
      const bool stop_on_signal = prm.get_bool("Stop on signal");
      prm.leave_subsection();
      for (const auto &c : parts)
        checkpointable = checkpointable && c->can_checkpoint();
      require(
        checkpointable ||
          (interval_steps == 0 && interval_seconds == 0 && !resuming),
        (resuming ? "--resume" : "Checkpoint/Interval steps") +
          std::string(": the components of this scene (") + components +
          ") cannot write checkpoints yet (fluid and coupled scenes can)");
      info =
        CheckpointInfo{0, n_ranks, scene_fingerprint(prm), scene_directory};
      require(
        !resuming || info.fingerprint == resumed.fingerprint,
        "--resume " + resume_directory +
          ": the checkpoint belongs to another scene (its parameters differ "
          "from " +
          file + ")");
      if (checkpointable && stop_on_signal)
        {
          std::signal(SIGTERM, request_stop);
          std::signal(SIGINT, request_stop);
        }
    }

    void
    SceneRun::run_components()
    {
      try
        {
          for (auto &c : parts)
            c->setup();
          stage = "time loop";
          if (resuming)
            {
              dealii::Timer reading;
              read_checkpoint(out_dir, parts, resumed, comm);
              summary.set("checkpoint_read_seconds", reading.wall_time());
              step = resumed.step;
              log << "Resumed from the checkpoint of step " << step << " in "
                  << out_dir << "/checkpoint\n";
            }
          run_time_loop();
          for (auto &c : parts)
            c->finish();
        }
      catch (...)
        {
          // A component that stops keeps what is known: summary.json with
          // status failed (a failure while summarising must not hide the
          // original error).
          fill_failure_summary();
          summary.set("wall_seconds", wall.wall_time());
          if (rank == 0)
            summary.write(out_dir);
          throw;
        }
    }

    void
    SceneRun::run_time_loop()
    {
      double last_checkpoint = wall.wall_time();
      bool   running         = true;
      while (running)
        {
          running = false;
          for (auto &c : parts)
            if (!c->finished())
              {
                c->advance();
                running = true;
              }
          if (!running)
            break;
          ++step;
          if (checkpointable)
            {
              // rank 0's clock and any rank's signal decide for all
              int due[2] = {interval_steps > 0 && step % interval_steps == 0,
                            int(stop_requested)};
              if (rank == 0 && interval_seconds > 0 &&
                  wall.wall_time() - last_checkpoint >= interval_seconds)
                due[0] = 1;
              MPI_Allreduce(MPI_IN_PLACE, due, 2, MPI_INT, MPI_MAX, comm);
              if (due[0] || due[1])
                {
                  CheckpointInfo now   = info;
                  now.step             = step;
                  const double started = wall.wall_time();
                  checkpoint_bytes =
                    write_checkpoint(out_dir, parts, now, comm);
                  last_checkpoint = wall.wall_time();
                  checkpoint_seconds += last_checkpoint - started;
                  ++checkpoints_written;
                }
              if (due[1])
                {
                  stopped = true;
                  log << "Stopped by a signal after step " << step
                      << " with a checkpoint; continue with: "
                      << "ifed --resume " << out_dir << "\n";
                  break;
                }
            }
          if (kill_after > 0 && step == kill_after)
            std::raise(SIGKILL);
        }
    }

    void
    SceneRun::report_results(std::string &report, bool &checks_passed)
    {
      for (auto &c : parts)
        c->fill_summary(summary);
      fill_checkpoint_summary();

      summary.set("wall_seconds", wall.wall_time());
      if (stopped)
        {
          summary.set("status", "stopped");
          if (rank == 0)
            summary.write(out_dir);
          checks_passed = true;
          return;
        }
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

    void
    SceneRun::fill_checkpoint_summary()
    {
      if (checkpoints_written == 0)
        return;
      summary.set("checkpoints_written", double(checkpoints_written));
      summary.set("checkpoint_write_seconds_mean",
                  checkpoint_seconds / checkpoints_written);
      summary.set("checkpoint_megabytes_per_rank_max",
                  dealii::Utilities::MPI::max(double(checkpoint_bytes), comm) /
                    1e6);
    }

    void
    SceneRun::fill_failure_summary()
    {
      for (auto &c : parts)
        try
          {
            c->fill_summary(summary);
          }
        catch (...)
          {
          }
      for (auto &c : parts)
        {
          const std::string own = c->failure_stage(step);
          if (!own.empty())
            stage = own;
        }
      summary.set("status", "failed");
      summary.set("error", current_error_message());
      summary.set("failed_in", stage);
      summary.set("failed_after_step", double(step));
    }
  } // namespace internal
} // namespace ifed
