// ifed-heart: checkpoint files.
#include <deal.II/base/mpi.h>

#include <ifed/base/binary_io.h>
#include <ifed/base/collective_error.h>
#include <ifed/base/exceptions.h>
#include <ifed/scene/checkpoint.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace ifed
{
  namespace
  {
    // the format's version is the last character: a checkpoint of another
    // version is refused
    const char magic[8] = {'I', 'F', 'E', 'D', 'C', 'K', 'P', '2'};

    std::string
    rank_file(const std::string &dir, const unsigned int rank)
    {
      return dir + "/rank-" + std::to_string(rank) + ".bin";
    }
  } // namespace

  std::size_t
  write_checkpoint(const std::string &output_directory,
                   const std::vector<std::unique_ptr<Component>> &components,
                   const CheckpointInfo                          &info,
                   const MPI_Comm                                 comm)
  {
    namespace fs             = std::filesystem;
    const unsigned int rank  = dealii::Utilities::MPI::this_mpi_process(comm);
    const std::string  fresh = output_directory + "/checkpoint.new";
    const std::string  final = output_directory + "/checkpoint";
    int                ok    = 1;
    if (rank == 0)
      {
        std::error_code error;
        fs::remove_all(fresh, error);
        ok = fs::create_directories(fresh, error) ? 1 : 0;
      }
    require(dealii::Utilities::MPI::min(ok, comm) == 1,
            "Checkpoint: cannot create <" + fresh + ">");
    // this rank's components, then the file: header, length, bytes, checksum
    std::ostringstream state;
    for (const auto &c : components)
      c->save(state);
    const std::string bytes = state.str();
    {
      std::ofstream out(rank_file(fresh, rank), std::ios::binary);
      out.write(magic, sizeof(magic));
      binary::write(out, info.fingerprint);
      binary::write(out, info.ranks);
      binary::write(out, rank);
      binary::write(out, info.step);
      binary::write(out, bytes);
      binary::write(out, binary::fnv1a(bytes.data(), bytes.size()));
      out.close();
      ok = out ? 1 : 0;
    }
    require(dealii::Utilities::MPI::min(ok, comm) == 1,
            "Checkpoint: cannot write <" + rank_file(fresh, rank) +
              "> (disk full?); the last checkpoint is kept");
    if (rank == 0)
      {
        {
          std::ofstream out(fresh + "/checkpoint.info");
          out << "step " << info.step << "\nranks " << info.ranks
              << "\nfingerprint " << info.fingerprint << "\nscene_directory "
              << info.scene_directory << "\n";
        }
        // replace the last checkpoint only now that the new one is whole
        std::error_code error;
        fs::remove_all(final + ".old", error);
        if (fs::exists(final))
          fs::rename(final, final + ".old");
        fs::rename(fresh, final);
        fs::remove_all(final + ".old", error);
      }
    MPI_Barrier(comm);
    return sizeof(magic) + sizeof(info.fingerprint) + sizeof(info.ranks) +
           sizeof(rank) + sizeof(info.step) + sizeof(std::uint64_t) +
           bytes.size() + sizeof(std::uint64_t);
  }

  CheckpointInfo
  read_checkpoint_info(const std::string &output_directory)
  {
    const std::string path = output_directory + "/checkpoint/checkpoint.info";
    std::ifstream     in(path);
    require(bool(in),
            "--resume " + output_directory + ": no checkpoint there (" + path +
              " is missing)");
    CheckpointInfo info;
    std::string    key;
    bool           step = false, ranks = false, fingerprint = false;
    while (in >> key)
      {
        if (key == "step")
          step = bool(in >> info.step);
        else if (key == "ranks")
          ranks = bool(in >> info.ranks);
        else if (key == "fingerprint")
          fingerprint = bool(in >> info.fingerprint);
        else if (key == "scene_directory")
          {
            std::getline(in >> std::ws, info.scene_directory);
          }
      }
    require(step && ranks && fingerprint,
            "--resume " + output_directory + ": " + path + " is corrupt");
    return info;
  }

  void
  read_checkpoint(const std::string &output_directory,
                  const std::vector<std::unique_ptr<Component>> &components,
                  const CheckpointInfo                          &expected,
                  const MPI_Comm                                 comm)
  {
    const unsigned int rank = dealii::Utilities::MPI::this_mpi_process(comm);
    const std::string  path = rank_file(output_directory + "/checkpoint", rank);
    std::string        problem;
    try
      {
        std::ifstream in(path, std::ios::binary);
        require(bool(in), "cannot open it");
        char m[sizeof(magic)];
        in.read(m, sizeof(m));
        require(bool(in) && std::equal(m, m + sizeof(m), magic),
                "it is not an ifed checkpoint of this version (format " +
                  std::string(magic, sizeof(magic)) + ")");
        std::uint64_t      fingerprint = 0;
        unsigned int       ranks = 0, file_rank = 0;
        unsigned long long step = 0;
        binary::read(in, fingerprint);
        binary::read(in, ranks);
        binary::read(in, file_rank);
        binary::read(in, step);
        require(fingerprint == expected.fingerprint,
                "it belongs to another scene (its parameters differ from the "
                "scene's used_parameters.prm)");
        require(ranks == expected.ranks && file_rank == rank &&
                  step == expected.step,
                "it was written by a run on " + std::to_string(ranks) +
                  " ranks: resume with mpirun -np " + std::to_string(ranks));
        std::string bytes;
        binary::read(in, bytes);
        std::uint64_t checksum = 0;
        binary::read(in, checksum);
        require(checksum == binary::fnv1a(bytes.data(), bytes.size()),
                "its checksum does not match (corrupt)");
        std::istringstream state(bytes);
        for (const auto &c : components)
          c->load(state);
        require(state.peek() == std::char_traits<char>::eof(),
                "it holds more than this scene's state");
      }
    catch (const std::exception &e)
      {
        problem = e.what();
      }
    // every rank stops with the first failing rank's problem
    if (!problem.empty())
      problem = "--resume " + output_directory +
                ": the checkpoint file of rank " + std::to_string(rank) + " (" +
                rank_file(output_directory + "/checkpoint", rank) +
                ") cannot be used: " + problem;
    throw_on_every_rank<InputError>(problem, comm);
  }
} // namespace ifed
