// ifed::oscillation_statistics (Turek & Hron's mean +- amplitude [frequency])
// on sampled signals with known answers:
//  - y = m + a (sin x + cos(2x)/4), x = 2 pi f t (a second harmonic, as the
//    drag of FSI3 has), m = 2, a = 3, f = 5.46 Hz, over 7.3 periods sampled
//    at 20 kHz: g(x) = sin x + cos(2x)/4 has g' = cos x (1 - sin x), so its
//    extrema are g(pi/2) = 3/4 and g(-pi/2) = -5/4: midrange m - a/4 (not the
//    time mean m), amplitude a. The sampled extrema approach these to
//    O((2 pi f dt)^2 a) = 9e-6 (bound 1e-4); the frequency is exact up to the
//    linear interpolation of the crossings, O((2 pi f dt)^2) relative (bound
//    1e-5);
//  - the same plus noise 0.3 a sin(2 pi 15.37 f t): without the hysteresis
//    (a crossing counts only after the signal fell below midrange - amplitude
//    / 2) the noise's steeper slope would add crossings at every period; with
//    it one per period, each shifted by at most asin(0.3) / (2 pi) = 0.049 of
//    a period, so over the 6 periods between the first and last crossing the
//    frequency is within 2 x 0.049 / 6 = 1.6 % (bound 2 %), 7 crossings;
//  - the same two signals written as a CSV series and read back by
//    write_series_statistics (what 'ifed --statistics' prints): the same
//    midrange, amplitude and frequency to its 10 printed digits (bound 1e-8
//    relative); a column the file lacks and a field that is not a number
//    are refused naming the column, the line and the field;
//  - fewer than two upward crossings (a monotone ramp, a constant): frequency
//  0;
//  - an empty signal: all zero.
#include <ifed/base/summary.h>

#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "../tests.h"

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  ifed_tests::initlog();
  const double pi = 3.14159265358979323846, m = 2, a = 3, f = 5.46, dt = 5e-5;
  const auto   yes = [](const bool ok) { return ifed_tests::yes(ok); };

  std::vector<double> t, y;
  for (double s = 0.1; s < 0.1 + 7.3 / f; s += dt)
    {
      t.push_back(s);
      y.push_back(
        m + a * (std::sin(2 * pi * f * s) + 0.25 * std::cos(4 * pi * f * s)));
    }
  const auto o = ifed::oscillation_statistics(t, y);
  dealii::deallog << "two harmonics: midrange within 1e-4: "
                  << yes(std::abs(o.midrange - (m - 0.25 * a)) < 1e-4)
                  << ", amplitude within 1e-4: "
                  << yes(std::abs(o.amplitude - a) < 1e-4)
                  << ", frequency within 1e-5 relative: "
                  << yes(std::abs(o.frequency / f - 1) < 1e-5)
                  << ", upward crossings: " << o.crossings << std::endl;

  std::vector<double> noisy(y);
  for (std::size_t i = 0; i < t.size(); ++i)
    noisy[i] += 0.3 * a * std::sin(2 * pi * 15.37 * f * t[i]);
  const auto n = ifed::oscillation_statistics(t, noisy);
  dealii::deallog << "with noise: frequency within 2 % relative: "
                  << yes(std::abs(n.frequency / f - 1) < 0.02)
                  << ", upward crossings: " << n.crossings << std::endl;

  {
    const std::string path = "series_statistics.csv";
    {
      std::ofstream csv(path);
      csv << "step,t,clean,noisy\n" << std::setprecision(17);
      for (std::size_t i = 0; i < t.size(); ++i)
        csv << i << "," << t[i] << "," << y[i] << "," << noisy[i] << "\n";
    }
    std::ostringstream printed;
    ifed::write_series_statistics(path, 0, {"clean", "noisy"}, printed);
    std::istringstream lines(printed.str());
    std::string        line;
    std::getline(lines, line); // the header comment
    bool same = true;
    for (const auto *expected : {&o, &n})
      {
        std::string name;
        double      midrange, amplitude, frequency;
        lines >> name >> midrange >> amplitude >> frequency;
        const auto close = [](const double a, const double b) {
          return std::abs(a - b) <= 1e-8 * std::abs(b);
        };
        same = same && close(midrange, expected->midrange) &&
               close(amplitude, expected->amplitude) &&
               close(frequency, expected->frequency);
        std::getline(lines, line);
      }
    dealii::deallog << "read back from a CSV series: the same statistics: "
                    << yes(same) << std::endl;
    try
      {
        ifed::write_series_statistics(path, 0, {"lift"}, printed);
        dealii::deallog << "a missing column: refused "
                        << ifed_tests::yes(false) << std::endl;
      }
    catch (const std::exception &e)
      {
        dealii::deallog << "a missing column: " << e.what() << std::endl;
      }
    std::ofstream("bad_series.csv") << "step,t,lift\n0,0,1\n1,0.1,abc\n";
    try
      {
        ifed::write_series_statistics("bad_series.csv", 0, {}, printed);
        dealii::deallog << "a field that is not a number: refused "
                        << ifed_tests::yes(false) << std::endl;
      }
    catch (const std::exception &e)
      {
        dealii::deallog << "a field that is not a number: " << e.what()
                        << std::endl;
      }
  }

  std::vector<double> ramp(t.size()), constant(t.size(), 1.0);
  for (std::size_t i = 0; i < t.size(); ++i)
    ramp[i] = t[i];
  const auto r = ifed::oscillation_statistics(t, ramp),
             c = ifed::oscillation_statistics(t, constant);
  dealii::deallog << "ramp: frequency " << r.frequency << ", crossings "
                  << r.crossings << "; constant: amplitude " << c.amplitude
                  << ", frequency " << c.frequency << std::endl;
  const auto e = ifed::oscillation_statistics({}, {});
  dealii::deallog << "empty: " << e.midrange << " " << e.amplitude << " "
                  << e.frequency << std::endl;
}
