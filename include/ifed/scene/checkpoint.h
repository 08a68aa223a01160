// ifed-heart: checkpoints of a scene, written and read by every rank.
#ifndef ifed_scene_checkpoint_h
#define ifed_scene_checkpoint_h

#include <ifed/scene/component.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <mpi.h>

namespace ifed
{
  /** What a checkpoint says of itself (checkpoint/checkpoint.info). */
  struct CheckpointInfo
  {
    unsigned long long step =
      0; ///< the scene's steps (rounds of advances) done
    unsigned int  ranks       = 0;
    std::uint64_t fingerprint = 0; ///< of the scene's parameters
    std::string
      scene_directory; ///< where the scene's relative file names point
  };

  /**
   * Write the state of every component to <output>/checkpoint/ (one file
   * per rank, rank-<r>.bin, with a header and a checksum, and
   * checkpoint.info): first into checkpoint.new/, which replaces the last
   * checkpoint only when every rank has written, so a run killed at any
   * moment leaves a whole checkpoint. Collective. Returns the size of this
   * rank's file in bytes.
   */
  std::size_t
  write_checkpoint(const std::string &output_directory,
                   const std::vector<std::unique_ptr<Component>> &components,
                   const CheckpointInfo                          &info,
                   MPI_Comm                                       comm);

  /** The info of the checkpoint in @p output_directory (throws InputError
   * naming what is wrong). */
  CheckpointInfo
  read_checkpoint_info(const std::string &output_directory);

  /**
   * Restore every component from this rank's file, checking its header
   * against @p expected (the scene's fingerprint and rank count) and its
   * checksum. Collective.
   */
  void
  read_checkpoint(const std::string &output_directory,
                  const std::vector<std::unique_ptr<Component>> &components,
                  const CheckpointInfo                          &expected,
                  MPI_Comm                                       comm);
} // namespace ifed

#endif
