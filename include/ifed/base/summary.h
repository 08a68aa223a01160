// ifed-heart: summary.json, CSV time series and the verification report.
#ifndef ifed_base_summary_h
#define ifed_base_summary_h

#include <functional>
#include <iosfwd>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace ifed
{
  /**
   * The flat JSON object of a run's key results. Keys are snake_case and end
   * in their unit where they have one. Insertion order is kept.
   */
  class Summary
  {
  public:
    void
    set(const std::string &key, const double value);
    void
    set(const std::string &key, const std::string &value);

    /** Every key of @p other, with @p prefix, in its order (replacing keys of
     * that name). */
    void
    add_prefixed(const Summary &other, const std::string &prefix);
    /** Every key k of @p other as @p rename (k), in its order. */
    void
    add_renamed(const Summary                                         &other,
                const std::function<std::string(const std::string &)> &rename);

    bool
    has(const std::string &key) const;
    double
    get(const std::string &key) const;

    /** Write <directory>/summary.json atomically (temporary name, rename). */
    void
    write(const std::string &directory) const;

  private:
    std::vector<std::pair<std::string, std::string>> entries; // key, JSON text
    std::map<std::string, double>                    numbers;
  };

  /** A CSV time series with a header line, rewritten atomically on flush. */
  class CsvSeries
  {
  public:
    CsvSeries() = default;
    CsvSeries(const std::string &path, const std::vector<std::string> &columns);
    void
    add_row(const std::vector<double> &values);
    void
    flush() const;
    /** The position of the column named @p name, or -1. */
    int
    column_index(const std::string &name) const;
    /** The rows so far, and their replacement (a resumed run continues the
     * series of its checkpoint). */
    const std::vector<std::vector<double>> &
    all_rows() const
    {
      return rows;
    }
    void
    set_rows(const std::vector<std::vector<double>> &r)
    {
      rows = r;
    }

  private:
    std::string                      path;
    std::vector<std::string>         columns;
    std::vector<std::vector<double>> rows;
  };

  /**
   * The statistics of a periodic signal in the convention of Turek & Hron
   * (2006): midrange (max + min)/2 (their "mean"), amplitude (max - min)/2,
   * and the frequency from the upward crossings of the midrange (linearly
   * interpolated between samples): (crossings - 1) / (last - first crossing
   * time), 0 with fewer than two crossings. A crossing counts only after the
   * signal was below midrange - amplitude/2 since the last one, so that
   * noise smaller than half the amplitude adds no crossings.
   */
  struct OscillationStatistics
  {
    double       midrange  = 0;
    double       amplitude = 0;
    double       frequency = 0;
    unsigned int crossings = 0;
  };

  OscillationStatistics
  oscillation_statistics(const std::vector<double> &t,
                         const std::vector<double> &y);

  /**
   * The oscillation statistics of columns of a CSV series (a header line of
   * names, then rows of numbers, as structure_series.csv) over the rows with
   * t >= @p from: one line per column, "name midrange amplitude frequency
   * crossings". @p columns empty: every column but step and t. Throws a
   * message naming the file or the column on bad input.
   */
  void
  write_series_statistics(const std::string              &path,
                          const double                    from,
                          const std::vector<std::string> &columns,
                          std::ostream                   &out);

  /** Write @p text to @p path through a temporary file and a rename. */
  void
  write_file_atomically(const std::string &path, const std::string &text);

  /**
   * Verification checks of a scene: "key: reference: tolerance" entries,
   * separated by ';'. Each compares summary[key] with the reference.
   */
  struct Check
  {
    std::string key;
    double      reference;
    double      tolerance;
    /** A regression pin (the code's own earlier value), not a reference. */
    bool pin = false;
  };

  std::vector<Check>
  parse_checks(const std::string &text, const std::string &parameter_name);

  /**
   * Evaluate the checks. Returns the report text: one deterministic line per
   * check ("check <key>: PASS" or "FAIL ..."), and sets @p all_passed.
   * Measured values are in the log and in summary.json, not in this text,
   * so that the report does not depend on round-off.
   */
  std::string
  evaluate_checks(const std::vector<Check> &checks,
                  const Summary            &summary,
                  bool                     &all_passed,
                  std::string              &log_text);
} // namespace ifed

#endif
