// The fluid's field output holds the solver's values at the right cells:
// the HDF5 file written in parallel is read back (every rank reads the whole
// dataset) and compared with each rank's own cells of p and of all 3
// components of the cell-averaged u (exact equality: the same doubles); the
// XDMF file names the grid and the datasets; the VTU pieces together have
// one cell per grid cell and the PVTU lists every piece.
#include <deal.II/base/hdf5.h>

#include <sstream>

#include "../tests.h"
#include "fluid_helpers.h"
#include <sys/stat.h>

using ifed_tests::count_of;
using ifed_tests::read_file;

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const unsigned int                       rank =
    dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD);
  const unsigned int ranks =
    dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD);
  if (rank == 0)
    ifed_tests::initlog();
  for (const std::string format : {"hdf5", "vtu"})
    {
      const std::string dir = "out-" + format;
      if (rank == 0)
        mkdir(dir.c_str(), 0755);
      MPI_Barrier(MPI_COMM_WORLD);
      auto prm = ifed_tests::fluid_parameters(
        ifed_tests::beltrami_3d(12) +
        "subsection Time\nset Maximum steps = 2\nend\n"
        "subsection Output\nset Format = " +
        format + "\nend\n");
      prm.write_vtu        = true;
      prm.output_directory = dir;
      std::ostringstream           quiet;
      ifed::fluid::NavierStokes<3> solver(prm, MPI_COMM_WORLD, quiet);
      solver.setup();
      solver.run(true);
      const auto &L = solver.layout();
      if (format == "hdf5")
        {
          dealii::HDF5::File file(dir + "/fluid-00001.h5",
                                  dealii::HDF5::File::FileAccessMode::open,
                                  MPI_COMM_WORLD);
          const auto p = file.open_dataset("p").read<std::vector<double>>();
          const auto u = file.open_dataset("u").read<std::vector<double>>();
          bool same    = p.size() == 12 * 12 * 12 && u.size() == 3 * p.size();
          for (int k = L.begin[2]; k < L.end[2] && same; ++k)
            for (int j = L.begin[1]; j < L.end[1]; ++j)
              for (int i = L.begin[0]; i < L.end[0]; ++i)
                {
                  const std::size_t c  = (std::size_t(k) * 12 + j) * 12 + i,
                                    id = L.index(i, j, k);
                  same                 = same && p[c] == solver.state().p[id];
                  // every component of the cell-averaged u (x, y, z)
                  for (unsigned int d = 0; d < 3; ++d)
                    same =
                      same && u[3 * c + d] ==
                                0.5 * (solver.state().u[d][id] +
                                       solver.state().u[d][id + L.stride[d]]);
                }
          int ok = same ? 1 : 0;
          MPI_Allreduce(MPI_IN_PLACE, &ok, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
          const std::string xdmf =
            rank == 0 ? read_file(dir + "/fluid.xdmf") : "";
          if (rank == 0)
            {
              dealii::deallog
                << "HDF5 p and u equal the solver's cells on every rank: "
                << ifed_tests::yes(ok) << std::endl;
              dealii::deallog
                << "XDMF: 2 steps, 3D co-rectilinear grid of 13^3 points, 4 "
                   "fields each: "
                << ifed_tests::yes(count_of(xdmf, "<Time ") == 2 &&
                                   count_of(xdmf, "Dimensions=\"13 13 13\"") ==
                                     2 &&
                                   count_of(xdmf, "<Attribute ") == 8)
                << std::endl;
            }
        }
      else if (rank == 0)
        {
          const std::string pvtu  = read_file(dir + "/fluid-00001.pvtu");
          unsigned int      cells = 0;
          for (unsigned int r = 0; r < ranks; ++r)
            {
              const std::string piece =
                read_file(dir + "/fluid-00001." + std::to_string(r) + ".vtu");
              const auto at = piece.find("NumberOfCells=\"");
              if (at != std::string::npos)
                cells += std::stoi(piece.substr(at + 15));
            }
          dealii::deallog << "VTU: the pieces hold 12^3 cells, the PVTU lists "
                             "every piece, the PVD two steps: "
                          << ifed_tests::yes(
                               cells == 12 * 12 * 12 &&
                               count_of(pvtu, "<Piece ") == ranks &&
                               count_of(read_file(dir + "/fluid.pvd"),
                                        "<DataSet ") == 2)
                          << std::endl;
        }
    }
}
