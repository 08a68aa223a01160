// Fibre frames read from file (Structure/Fibres/Rule = file): transmural
// Laplace fibres on the coarse Land LV are written per cell (Output file),
// read back by a second run that writes them again. The frames (fibre f,
// sheet s and sheet-normal n directions: every column of the CSV) must survive
// the round trip to the 10 digits the CSV holds (1e-9: the file's
// precision), for every cell. Every rank reads the whole file and matches
// its cells by their centres, so the 2-rank variant reads on a split mesh.
// A file that lacks cells is refused with a message naming the parameter.
#include <ifed/base/exceptions.h>
#include <ifed/scene/application.h>

#include <cmath>
#include <sstream>

#include "../tests.h"

std::vector<std::vector<double>>
read_csv(const std::string &path)
{
  std::ifstream                    in(path);
  std::string                      line;
  std::vector<std::vector<double>> rows;
  std::getline(in, line); // header
  while (std::getline(in, line))
    {
      std::vector<double> v;
      std::stringstream   ss(line);
      for (std::string item; std::getline(ss, item, ',');)
        v.push_back(std::stod(item));
      rows.push_back(v);
    }
  return rows;
}

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const bool                               root =
    dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0;
  // the solvers of the scenes log to deallog: keep only our lines in "output"
  std::ofstream *out = nullptr;
  if (root)
    {
      out = &ifed_tests::initlog();
      dealii::deallog.detach();
    }
  const std::string common =
    "set Components = structure\nset Overwrite output = true\n"
    "subsection Structure\n  set Element degree = 1\n"
    "  subsection Mesh\n    set Source = lv_ellipsoid\n    set Mesh size = 4\n "
    " end\n"
    "  subsection Material 0\n    set Preset = ventricles\n    set Beta = "
    "100\n  end\n"
    "  subsection Boundary conditions\n    set Dirichlet = 3: xyz\n"
    "    set Pressure unit = mmHg\n    set Pressure = 1: 0.1\n  end\n"
    "  subsection Nonlinear solver\n    set Linear solver = direct\n  end\n"
    "  set Write VTU = false\n";
  const std::string write_prm =
    common + "  subsection Fibres\n    set Rule = laplace_transmural\n"
             "    set Helix angle endocardium = 60\n    set Helix angle "
             "epicardium = -60\n"
             "    set Output file = fibres.csv\n  end\nend\nset Output "
             "directory = out-write\n";
  const std::string read_prm = common +
                               "  subsection Fibres\n    set Rule = file\n    "
                               "set Input file = out-write/fibres.csv\n"
                               "    set Output file = fibres.csv\n  "
                               "end\nend\nset Output directory = out-read\n";
  const std::string missing_prm =
    common +
    "  subsection Fibres\n    set Rule = file\n    set Input file = half.csv\n"
    "  end\nend\nset Output directory = out-missing\n";
  if (root)
    {
      std::ofstream("write.prm") << write_prm;
      std::ofstream("read.prm") << read_prm;
      std::ofstream("missing.prm") << missing_prm;
    }
  MPI_Barrier(MPI_COMM_WORLD);
  std::string report;
  bool        passed;
  ifed::run_scene("write.prm", MPI_COMM_WORLD, report, passed);
  ifed::run_scene("read.prm", MPI_COMM_WORLD, report, passed);
  if (root)
    {
      const auto a = read_csv("out-write/fibres.csv"),
                 b = read_csv("out-read/fibres.csv");
      double worst = a.size() == b.size() && !a.empty() ? 0.0 : 1e300;
      // rows may come in another order: match by centre
      for (const auto &ra : a)
        {
          double best = 1e300;
          for (const auto &rb : b)
            {
              double d = 0, e = 0;
              for (unsigned int q = 0; q < 3; ++q)
                d = std::max(d, std::abs(ra[q] - rb[q]));
              if (d > 1e-9)
                continue;
              // the whole frame: f (columns 3-5), s (6-8) and n (9-11)
              if (ra.size() != 12 || rb.size() != 12)
                e = 1e300;
              for (unsigned int q = 3; q < std::min(ra.size(), rb.size()); ++q)
                e = std::max(e, std::abs(ra[q] - rb[q]));
              best = std::min(best, e);
            }
          worst = std::max(worst, best);
        }
      *out << "DEAL::cells written and read: "
           << (a.size() == b.size() ? "same count" : "DIFFERENT")
           << "; fibre frames (f, s, n) agree to 1e-9: "
           << ifed_tests::yes(worst <= 1e-9) << std::endl;
      std::cout << a.size() << " cells, worst " << worst << "\n";
      // a file that lacks half of the cells
      std::ifstream in("out-write/fibres.csv");
      std::ofstream half("half.csv");
      std::string   line;
      for (unsigned int n = 0; std::getline(in, line); ++n)
        if (n < a.size() / 2)
          half << line << "\n";
    }
  MPI_Barrier(MPI_COMM_WORLD);
  try
    {
      ifed::run_scene("missing.prm", MPI_COMM_WORLD, report, passed);
      if (root)
        *out << "DEAL::a file lacking cells is refused: "
             << ifed_tests::yes(false) << std::endl;
    }
  catch (const ifed::InputError &e)
    {
      const std::string what = e.what();
      if (root)
        *out << "DEAL::a file lacking cells is refused with a message naming "
                "Structure/Fibres/Input file: "
             << ifed_tests::yes(what.find("Structure/Fibres/Input file") !=
                                std::string::npos)
             << std::endl;
    }
}
