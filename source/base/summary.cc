// ifed-heart: summary.json, CSV series and checks.
#include <ifed/base/exceptions.h>
#include <ifed/base/strings.h>
#include <ifed/base/summary.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>

namespace ifed
{
  namespace
  {
    std::string
    json_number(const double v)
    {
      if (!std::isfinite(v))
        return "null";
      std::ostringstream s;
      s << std::setprecision(std::numeric_limits<double>::max_digits10) << v;
      return s.str();
    }
  } // namespace

  void
  write_file_atomically(const std::string &path, const std::string &text)
  {
    const std::string tmp = path + ".tmp";
    {
      std::ofstream out(tmp);
      require(static_cast<bool>(out), "cannot write file <" + tmp + ">");
      out << text;
      out.close();
      require(static_cast<bool>(out), "writing file <" + tmp + "> failed");
    }
    require(std::rename(tmp.c_str(), path.c_str()) == 0,
            "cannot rename <" + tmp + "> to <" + path + ">");
  }

  void
  Summary::add_prefixed(const Summary &other, const std::string &prefix)
  {
    add_renamed(other, [&](const std::string &key) { return prefix + key; });
  }

  void
  Summary::add_renamed(
    const Summary                                         &other,
    const std::function<std::string(const std::string &)> &rename)
  {
    for (const auto &[key, text] : other.entries)
      {
        const std::string name = rename(key);
        const auto        n    = other.numbers.find(key);
        if (n != other.numbers.end())
          numbers[name] = n->second;
        bool replaced = false;
        for (auto &e : entries)
          if (e.first == name)
            {
              e.second = text;
              replaced = true;
            }
        if (!replaced)
          entries.emplace_back(name, text);
      }
  }

  void
  Summary::set(const std::string &key, const double value)
  {
    numbers[key] = value;
    for (auto &e : entries)
      if (e.first == key)
        {
          e.second = json_number(value);
          return;
        }
    entries.emplace_back(key, json_number(value));
  }

  void
  Summary::set(const std::string &key, const std::string &value)
  {
    std::string quoted = "\"";
    for (const char c : value)
      {
        if (c == '"' || c == '\\')
          quoted += '\\';
        if (c == '\n')
          {
            quoted += "\\n";
            continue;
          }
        quoted += c;
      }
    quoted += "\"";
    for (auto &e : entries)
      if (e.first == key)
        {
          e.second = quoted;
          return;
        }
    entries.emplace_back(key, quoted);
  }

  bool
  Summary::has(const std::string &key) const
  {
    return numbers.count(key) > 0;
  }

  double
  Summary::get(const std::string &key) const
  {
    const auto it = numbers.find(key);
    require(it != numbers.end(), "summary has no number <" + key + ">");
    return it->second;
  }

  void
  Summary::write(const std::string &directory) const
  {
    std::ostringstream s;
    s << "{\n";
    for (unsigned int i = 0; i < entries.size(); ++i)
      s << "  \"" << entries[i].first << "\": " << entries[i].second
        << (i + 1 < entries.size() ? ",\n" : "\n");
    s << "}\n";
    write_file_atomically(directory + "/summary.json", s.str());
  }

  CsvSeries::CsvSeries(const std::string              &path,
                       const std::vector<std::string> &columns)
      : path(path)
      , columns(columns)
  {
  }

  int
  CsvSeries::column_index(const std::string &name) const
  {
    const auto it = std::find(columns.begin(), columns.end(), name);
    return it == columns.end() ? -1 : int(it - columns.begin());
  }

  void
  CsvSeries::add_row(const std::vector<double> &values)
  {
    rows.push_back(values);
  }

  void
  CsvSeries::flush() const
  {
    if (path.empty())
      return;
    std::ostringstream s;
    for (unsigned int i = 0; i < columns.size(); ++i)
      s << columns[i] << (i + 1 < columns.size() ? "," : "\n");
    s << std::setprecision(12);
    for (const auto &r : rows)
      for (unsigned int i = 0; i < r.size(); ++i)
        s << r[i] << (i + 1 < r.size() ? "," : "\n");
    write_file_atomically(path, s.str());
  }

  OscillationStatistics
  oscillation_statistics(const std::vector<double> &t,
                         const std::vector<double> &y)
  {
    OscillationStatistics r;
    if (y.empty() || t.size() != y.size())
      return r;
    const auto [lo, hi] = std::minmax_element(y.begin(), y.end());
    r.midrange          = 0.5 * (*hi + *lo);
    r.amplitude         = 0.5 * (*hi - *lo);
    double first = 0, last = 0;
    bool   armed = y[0] < r.midrange - 0.5 * r.amplitude;
    for (std::size_t i = 1; i < y.size(); ++i)
      {
        if (armed && y[i - 1] < r.midrange && y[i] >= r.midrange)
          {
            last = t[i - 1] + (r.midrange - y[i - 1]) * (t[i] - t[i - 1]) /
                                (y[i] - y[i - 1]);
            if (r.crossings++ == 0)
              first = last;
            armed = false;
          }
        armed = armed || y[i] < r.midrange - 0.5 * r.amplitude;
      }
    if (r.crossings >= 2 && last > first)
      r.frequency = (r.crossings - 1) / (last - first);
    return r;
  }

  namespace
  {
    /** A CSV series: its header's column names and its rows of numbers (a
     * message naming the file and the line on anything else). */
    struct CsvTable
    {
      std::vector<std::string>         names;
      std::vector<std::vector<double>> rows;

      std::size_t
      index(const std::string &path, const std::string &name) const
      {
        const auto it = std::find(names.begin(), names.end(), name);
        require(it != names.end(),
                "the series <" + path + "> has no column <" + name + ">");
        return static_cast<std::size_t>(it - names.begin());
      }
    };

    CsvTable
    read_csv_table(const std::string &path)
    {
      std::ifstream in(path);
      require(static_cast<bool>(in), "cannot read the series <" + path + ">");
      CsvTable    table;
      std::string line, field;
      std::getline(in, line);
      for (std::istringstream header(line); std::getline(header, field, ',');)
        table.names.push_back(trim(field));
      for (unsigned int number = 2; std::getline(in, line); ++number)
        {
          const std::string where =
            "the series <" + path + ">, line " + std::to_string(number);
          std::vector<double> values;
          for (std::istringstream fields(line);
               std::getline(fields, field, ',');)
            {
              char *end = nullptr;
              values.push_back(std::strtod(field.c_str(), &end));
              require(end != field.c_str() && trim(end).empty(),
                      where + ": <" + field + "> is not a number");
            }
          require(values.size() == table.names.size(),
                  where + " has " + std::to_string(values.size()) +
                    " values for " + std::to_string(table.names.size()) +
                    " columns");
          table.rows.push_back(values);
        }
      return table;
    }
  } // namespace

  void
  write_series_statistics(const std::string              &path,
                          const double                    from,
                          const std::vector<std::string> &columns,
                          std::ostream                   &out)
  {
    const CsvTable           table = read_csv_table(path);
    const std::size_t        time  = table.index(path, "t");
    std::vector<std::size_t> selected;
    for (const auto &name : columns)
      selected.push_back(table.index(path, name));
    if (columns.empty())
      for (std::size_t c = 0; c < table.names.size(); ++c)
        if (table.names[c] != "step" && table.names[c] != "t")
          selected.push_back(c);
    std::vector<double>              t;
    std::vector<std::vector<double>> y(selected.size());
    for (const auto &row : table.rows)
      if (row[time] >= from)
        {
          t.push_back(row[time]);
          for (std::size_t k = 0; k < selected.size(); ++k)
            y[k].push_back(row[selected[k]]);
        }
    require(t.size() >= 2,
            "the series <" + path +
              "> has fewer than two rows from t = " + std::to_string(from));
    out << "# " << path << ", " << t.size() << " rows with " << t.front()
        << " <= t <= " << t.back()
        << ": column midrange amplitude frequency crossings\n";
    for (std::size_t k = 0; k < selected.size(); ++k)
      {
        const auto o = oscillation_statistics(t, y[k]);
        out << table.names[selected[k]] << " " << std::setprecision(10)
            << o.midrange << " " << o.amplitude << " " << o.frequency << " "
            << o.crossings << "\n";
      }
  }

  std::vector<Check>
  parse_checks(const std::string &text, const std::string &parameter_name)
  {
    std::vector<Check> checks;
    for (const std::string &item : split_trimmed(text, ';'))
      {
        // empty parts count: 'key: : 1' is malformed
        std::vector<std::string> parts;
        std::istringstream       in(item);
        std::string              part;
        while (std::getline(in, part, ':'))
          parts.push_back(trim(part));
        require(parts.size() == 3,
                parameter_name + ": <" + item +
                  "> is not of the form 'key: reference: tolerance'");
        Check c;
        c.key = parts[0];
        // a tolerance 'x%' is relative: x/100 of |reference|
        const bool relative = !parts[2].empty() && parts[2].back() == '%';
        if (relative)
          parts[2] = trim(parts[2].substr(0, parts[2].size() - 1));
        try
          {
            std::size_t n1 = 0, n2 = 0;
            c.reference = std::stod(parts[1], &n1);
            c.tolerance = std::stod(parts[2], &n2);
            require(n1 == parts[1].size() && n2 == parts[2].size(), "");
          }
        catch (...)
          {
            throw InputError(parameter_name + ": <" + item +
                             ">: reference and tolerance must be numbers");
          }
        if (relative)
          {
            require(c.reference != 0,
                    parameter_name + ": the relative tolerance of <" + c.key +
                      "> needs a reference other than 0");
            c.tolerance *= std::abs(c.reference) / 100.0;
          }
        require(c.tolerance > 0,
                parameter_name + ": tolerance of <" + c.key + "> must be > 0");
        checks.push_back(c);
      }
    return checks;
  }

  std::string
  evaluate_checks(const std::vector<Check> &checks,
                  const Summary            &summary,
                  bool                     &all_passed,
                  std::string              &log_text)
  {
    std::ostringstream report, log;
    all_passed = true;
    for (const auto &c : checks)
      {
        if (!summary.has(c.key))
          {
            report << (c.pin ? "pin " : "check ") << c.key
                   << ": FAIL (not in summary)\n";
            all_passed = false;
            continue;
          }
        const double v = summary.get(c.key);
        const bool   pass =
          std::isfinite(v) && std::abs(v - c.reference) <= c.tolerance;
        all_passed = all_passed && pass;
        // The value is printed too, so that the golden file of a test pins
        // it (numdiff: 1e-6 absolute or 1e-8 relative), which checks that 1
        // and 2 MPI ranks give the same answer.
        report << (c.pin ? "pin " : "check ") << c.key << " = "
               << std::setprecision(10) << v << ": " << (pass ? "PASS" : "FAIL")
               << " (reference " << c.reference << " +- " << c.tolerance
               << ")\n";
        log << std::setprecision(8) << (c.pin ? "pin " : "check ") << c.key
            << " = " << v << " (reference " << c.reference << " +- "
            << c.tolerance << ", error " << v - c.reference
            << "): " << (pass ? "PASS" : "FAIL") << "\n";
      }
    log_text = log.str();
    return report.str();
  }
} // namespace ifed
