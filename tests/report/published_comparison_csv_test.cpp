// The committed confirmation.csv and generalisation.csv of docs/results/controller-6d (and the
// follow-up's generalisation.csv) recomputed from the committed databases with plain SQL
// (tests/support/sql.h), independently of analysis/ and report/: every controller ×
// configuration of the database has one row; n, the means and standard errors of cost, pc, u
// and pc at 1800 s, the ratio of mean costs to the paper's controller on the common seeds, and
// the Wilcoxon p (computed here from the SQL differences by the rule docs/report.md gives: zero
// differences dropped, exact for n <= 50 without ties, else the normal approximation with tie
// and continuity corrections). The bootstrap interval needs the project's own generator: only
// lo <= ratio <= hi is checked.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "process.h"
#include "sql.h"

namespace swarmgrid {
namespace {

namespace fs = std::filesystem;
using test::SqlFile;

const fs::path kStudy = fs::path(SWARMGRID_SOURCE_DIR) / "docs/results/controller-6d";
const char* const kWheels[] = {"vl0", "vr0", "vl1", "vr1", "vl2", "vr2"};
const double kPaper[] = {-0.7, -1, 1, -1, -0.7, -1};

// The CSV's rows as fields; a quoted field may hold commas.
std::vector<std::vector<std::string>> read_csv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> row(1);
    bool quoted = false;
    for (const char c : line) {
      if (c == '"') {
        quoted = !quoted;
      } else if (c == ',' && !quoted) {
        row.emplace_back();
      } else {
        row.back() += c;
      }
    }
    rows.push_back(row);
  }
  return rows;
}

std::string exact(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

// The SQL condition selecting a CSV row's jobs: its wheels and its configuration
// ("groups=3, robots_per_group=10, bollards=false"; booleans are stored as 0 / 1).
std::string where_of(const std::vector<double>& wheels, const std::string& configuration,
                     const std::string& jobs = "j") {
  std::string where = "1";
  for (size_t k = 0; k < 6; ++k) {
    where += " AND " + jobs + ".\"" + std::string(kWheels[k]) + "\" = " + exact(wheels[k]);
  }
  std::istringstream parts(configuration);
  for (std::string part; std::getline(parts, part, ',');) {
    part.erase(0, part.find_first_not_of(' '));
    if (part.empty()) continue;
    const size_t eq = part.find('=');
    std::string value = part.substr(eq + 1);
    if (value == "true") value = "1";
    if (value == "false") value = "0";
    where += " AND " + jobs + ".\"" + part.substr(0, eq) + "\" = " + value;
  }
  return where;
}

struct Stat {
  int64_t n = 0;
  double mean = 0, sem = 0;
};

// Mean and standard error (sample std / √n) of `value` over the rows of `from` (two passes,
// in SQL).
Stat stat_of(const SqlFile& db, const std::string& value, const std::string& from) {
  const auto r =
      db.reals("WITH v AS (SELECT " + value + " AS x " + from +
               ") SELECT count(*), avg(x), "
               "(SELECT sum((x - m.a) * (x - m.a)) FROM v, (SELECT avg(x) AS a FROM v) m) "
               "FROM v")[0];
  Stat s;
  s.n = static_cast<int64_t>(r[0]);
  if (s.n == 0) return s;
  s.mean = r[1];
  s.sem = s.n > 1
              ? std::sqrt(r[2] / static_cast<double>(s.n - 1)) / std::sqrt(static_cast<double>(s.n))
              : 0;
  return s;
}

double normal_upper(double z) {
  return 0.5 * std::erfc(z / std::sqrt(2.0));
}

// The two-sided paired Wilcoxon signed-rank p of the differences d, by docs/report.md's rule.
double wilcoxon_p(std::vector<double> d) {
  d.erase(std::remove(d.begin(), d.end(), 0.0), d.end());
  const size_t n = d.size();
  if (n == 0) return 1;
  std::vector<size_t> order(n);
  for (size_t i = 0; i < n; ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](size_t a, size_t b) { return std::fabs(d[a]) < std::fabs(d[b]); });
  double w_plus = 0, ties = 0;
  for (size_t i = 0; i < n;) {
    size_t j = i;
    while (j < n && std::fabs(d[order[j]]) == std::fabs(d[order[i]])) ++j;
    const double rank = (static_cast<double>(i + 1) + static_cast<double>(j)) / 2;
    for (size_t k = i; k < j; ++k) {
      if (d[order[k]] > 0) w_plus += rank;
    }
    const double t = static_cast<double>(j - i);
    ties += t * t * t - t;
    i = j;
  }
  const double nd = static_cast<double>(n);
  const double total = nd * (nd + 1) / 2;
  if (n <= 50 && ties == 0) {
    // ways[s]: subsets of the ranks 1..n with sum s, each weighted 2^-n.
    std::vector<double> ways(static_cast<size_t>(total) + 1, 0);
    ways[0] = 1;
    for (size_t r = 1; r <= n; ++r) {
      for (size_t s = ways.size() - 1; s >= r; --s) ways[s] = (ways[s] + ways[s - r]);
      for (double& w : ways) w /= 2;
    }
    const double low = std::min(w_plus, total - w_plus);
    double tail = 0;
    for (size_t s = 0; static_cast<double>(s) <= low; ++s) tail += ways[s];
    return std::min(1.0, 2 * tail);
  }
  const double offset = w_plus - total / 2;
  const double sigma = std::sqrt(nd * (nd + 1) * (2 * nd + 1) / 24 - ties / 48);
  const double z = (offset - (offset > 0 ? 0.5 : offset < 0 ? -0.5 : 0)) / sigma;
  return std::min(1.0, 2 * normal_upper(std::fabs(z)));
}

void expect_near_rel(const std::string& csv, double sql, double rel, const std::string& what) {
  ASSERT_FALSE(csv.empty()) << what << " is empty";
  const double v = std::stod(csv);
  EXPECT_NEAR(v, sql, rel * std::max(std::fabs(sql), 1e-300)) << what;
}

// Every row of `csv_path` against SQL on `db_path`.
void expect_csv_is_sql(const fs::path& db_path, const fs::path& csv_path) {
  const SqlFile db(db_path);
  const auto csv = read_csv(test::read_file(csv_path));
  ASSERT_GT(csv.size(), 1u) << csv_path;
  const std::vector<std::string>& header = csv[0];
  std::map<std::string, size_t> col;
  for (size_t i = 0; i < header.size(); ++i) col[header[i]] = i;
  ASSERT_EQ(header.size(), 21u) << csv_path;
  // One row per controller × configuration of the database.
  std::vector<std::string> axes;
  for (const auto& row : db.rows("SELECT name FROM pragma_table_info('jobs') WHERE cid > 1")) {
    if (row[0] == "seed") break;
    axes.push_back("\"" + row[0] + "\"");
  }
  std::string cell;
  for (const std::string& a : axes) cell += (cell.empty() ? "" : ", ") + a;
  EXPECT_EQ(static_cast<int64_t>(csv.size() - 1),
            db.scalar("SELECT count(*) FROM (SELECT DISTINCT " + cell + " FROM jobs)"))
      << csv_path << " has not one row per controller × configuration";
  for (size_t i = 1; i < csv.size(); ++i) {
    const std::vector<std::string>& row = csv[i];
    ASSERT_EQ(row.size(), header.size()) << csv_path << " row " << i;
    std::vector<double> wheels;
    for (const char* w : kWheels) wheels.push_back(std::stod(row[col[w]]));
    const std::string configuration = row[col["configuration"]];
    SCOPED_TRACE(csv_path.filename().string() + " row " + std::to_string(i) + ": " +
                 row[col["label"]] + " " + configuration);
    const std::string from =
        "FROM jobs j JOIN results r ON r.job_id = j.id WHERE " + where_of(wheels, configuration);
    const Stat cost = stat_of(db, "r.cost", from);
    EXPECT_EQ(std::to_string(cost.n), row[col["n"]]);
    EXPECT_EQ(cost.n,
              db.scalar("SELECT count(*) FROM jobs j WHERE " + where_of(wheels, configuration)))
        << "not every job of this cell has a result";
    expect_near_rel(row[col["mean_cost"]], cost.mean, 1e-13, "mean_cost");
    expect_near_rel(row[col["sem_cost"]], cost.sem, 1e-9, "sem_cost");
    const Stat pc = stat_of(db, "r.pc", from);
    expect_near_rel(row[col["pc_mean"]], pc.mean, 1e-13, "pc_mean");
    if (pc.sem == 0) {
      EXPECT_EQ(std::stod(row[col["pc_sem"]]), 0) << "pc_sem";
    } else {
      expect_near_rel(row[col["pc_sem"]], pc.sem, 1e-9, "pc_sem");
    }
    const Stat u = stat_of(db, "r.u", from);
    expect_near_rel(row[col["u_mean"]], u.mean, 1e-13, "u_mean");
    expect_near_rel(row[col["u_sem"]], u.sem, 1e-9, "u_sem");
    const Stat pc_1800 =
        stat_of(db, "s.pc",
                "FROM jobs j JOIN series s ON s.job_id = j.id WHERE s.t = 1800 AND " +
                    where_of(wheels, configuration));
    ASSERT_GT(pc_1800.n, 0) << "no series row at 1800 s";
    expect_near_rel(row[col["pc_1800_mean"]], pc_1800.mean, 1e-13, "pc_1800_mean");
    if (pc_1800.sem == 0) {
      EXPECT_EQ(std::stod(row[col["pc_1800_sem"]]), 0) << "pc_1800_sem";
    } else {
      expect_near_rel(row[col["pc_1800_sem"]], pc_1800.sem, 1e-9, "pc_1800_sem");
    }
    const bool paper = std::equal(wheels.begin(), wheels.end(), kPaper);
    if (paper) {
      EXPECT_EQ(row[col["label"]], "P (the paper's)");
      EXPECT_EQ(row[col["ratio_to_paper"]], "");
      EXPECT_EQ(row[col["wilcoxon_p"]], "");
      continue;
    }
    // Paired by seed with P in the same configuration.
    const std::string pairs =
        "FROM jobs j JOIN results r ON r.job_id = j.id JOIN jobs pj ON pj.seed = j.seed JOIN "
        "results pr ON pr.job_id = pj.id WHERE " +
        where_of(wheels, configuration) + " AND " +
        where_of(std::vector<double>(kPaper, kPaper + 6), configuration, "pj");
    const auto means = db.reals("SELECT count(*), avg(r.cost), avg(pr.cost) " + pairs)[0];
    ASSERT_EQ(static_cast<int64_t>(means[0]), cost.n) << "seeds without P's run";
    const double ratio = means[1] / means[2];
    expect_near_rel(row[col["ratio_to_paper"]], ratio, 1e-13, "ratio_to_paper");
    EXPECT_LE(std::stod(row[col["ratio_lo"]]), std::stod(row[col["ratio_to_paper"]]));
    EXPECT_GE(std::stod(row[col["ratio_hi"]]), std::stod(row[col["ratio_to_paper"]]));
    std::vector<double> d;
    for (const auto& r : db.reals("SELECT r.cost - pr.cost " + pairs + " ORDER BY j.seed"))
      d.push_back(r[0]);
    expect_near_rel(row[col["wilcoxon_p"]], wilcoxon_p(d), 1e-9, "wilcoxon_p");
  }
}

TEST(PublishedComparisonCsv, ConfirmationCsvIsSqlOnTheConfirmationDatabase) {
  expect_csv_is_sql(kStudy / "confirmation.db", kStudy / "confirmation.csv");
}

TEST(PublishedComparisonCsv, GeneralisationCsvIsSqlOnTheGeneralisationDatabase) {
  expect_csv_is_sql(kStudy / "generalisation.db", kStudy / "generalisation.csv");
}

TEST(PublishedComparisonCsv, FollowUpCsvIsSqlOnItsDatabase) {
  expect_csv_is_sql(kStudy / "generalisation-r.db", kStudy / "followup-r/generalisation.csv");
}

// The test's own Wilcoxon against values fixed by hand: all 10 differences of one sign give the
// exact p = 2 / 2^10; W+ = 16290 of n = 200 (no ties) the normal approximation.
TEST(PublishedComparisonCsv, TheTestsWilcoxonMatchesKnownValues) {
  EXPECT_DOUBLE_EQ(wilcoxon_p({-1, -2, -3, -4, -5, -6, -7, -8, -9, -10}), 2.0 / 1024);
  EXPECT_DOUBLE_EQ(wilcoxon_p({1, -2, -3, -4, -5, -6, -7, -8, -9, -10}), 4.0 / 1024);
  std::vector<double> d;
  for (int i = 0; i < 200; ++i) d.push_back(i < 180 ? 1 + 0.01 * i : -50 - (i - 180));
  // z = (16290 - 10050 - 0.5) / sqrt(200 · 201 · 401 / 24) = 6239.5 / 819.61...
  const double z = 6239.5 / std::sqrt(200.0 * 201 * 401 / 24);
  EXPECT_NEAR(wilcoxon_p(d), std::erfc(z / std::sqrt(2.0)), 1e-25);
}

}  // namespace
}  // namespace swarmgrid
