// ifed-heart: test driver for .prm scene tests (TEST_TARGET of tests/).
// Runs a scene like ifed and writes the file "output" that the deal.II test
// harness compares: the scene's check lines (PASS/FAIL against the
// references in the scene's Verification/Checks), or, when the scene stops
// with an error, the error message with source paths replaced by $SRC (the
// error tests expect it: status 0, the golden decides). A failed check ends
// with status 2, so that the harness fails the test whatever the golden
// holds: a FAIL cannot be blessed into a golden.
#include <deal.II/base/mpi.h>

#include <ifed/base/summary.h>
#include <ifed/scene/application.h>

#include <iostream>

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const MPI_Comm                           comm = MPI_COMM_WORLD;
  const bool root = dealii::Utilities::MPI::this_mpi_process(comm) == 0;
  if (argc != 2)
    {
      std::cerr << "usage: ifed-test scene.prm\n";
      return 1;
    }
  std::string text;
  bool        passed = true;
  try
    {
      std::string report;
      ifed::run_scene(argv[1], comm, report, passed);
      text = report;
    }
  catch (const std::exception &e)
    {
      passed =
        true; // an error is what an error test expects: the golden decides
      text                  = std::string("error: ") + e.what() + "\n";
      const std::string src = IFED_SOURCE_DIR;
      for (std::size_t pos; (pos = text.find(src)) != std::string::npos;)
        text.replace(pos, src.size(), "$SRC");
      if (root)
        std::cerr << text;
    }
  if (root)
    ifed::write_file_atomically("output", "\n" + text);
  return passed ? 0 : 2;
}
