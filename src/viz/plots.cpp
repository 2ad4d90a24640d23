// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/viz/plots.hpp"

#include <sys/wait.h>

#include <cstdio>
#include <sstream>

#include "hormodular/error.hpp"
#include "hormodular/files.hpp"

namespace hormodular {

namespace fs = std::filesystem;

namespace {

std::string quoted(const fs::path& p) {
  std::string out = "'";
  for (char c : p.string()) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

std::string terminal(PlotFormat format) {
  return format == PlotFormat::Png ? "set terminal pngcairo size 900,700 enhanced font 'sans,11'\n"
                                   : "set terminal svg size 900,700 enhanced font 'sans,11'\n";
}
std::string extension(PlotFormat format) {
  return format == PlotFormat::Png ? ".png" : ".svg";
}

// Runs a gnuplot script; the plot appears under its name only when gnuplot succeeded.
void gnuplot(const std::string& script, const fs::path& output) {
  if (std::system("command -v gnuplot > /dev/null 2>&1") != 0)
    throw Error("gnuplot is not installed (apt-get install gnuplot-nox)");
  OutputFile file(output);
  const fs::path temporary = file.temporaryPath();
  FILE* pipe = ::popen("gnuplot 2>&1", "w");
  if (!pipe) throw Error("cannot start gnuplot");
  const std::string full = "set output " + quoted(temporary) + "\n" + script + "unset output\n";
  std::fputs(full.c_str(), pipe);
  const int status = ::pclose(pipe);
  std::error_code ec;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || fs::file_size(temporary, ec) == 0 || ec)
    throw Error({output.string(), 0}, "gnuplot could not draw this plot");
  file.commit();
}

void makeOutputFolder(const fs::path& folder) {
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec || !fs::is_directory(folder))
    throw Error({folder.string(), 0}, "cannot make the output folder" + (ec ? ": " + ec.message() : ""));
}

std::vector<std::string> csvHeader(const fs::path& csv) {
  std::istringstream in(readTextFile(csv));
  std::string line;
  std::getline(in, line);
  std::vector<std::string> columns;
  std::istringstream fields(line);
  std::string f;
  while (std::getline(fields, f, ',')) columns.push_back(f);
  return columns;
}

// A gnuplot string literal: gnuplot's enhanced text treats _ ^ @ & { } as markup, so they are escaped.
std::string label(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '_' || c == '^' || c == '@' || c == '&' || c == '{' || c == '}') out += "\\\\";
    out += c;
  }
  return out + "\"";
}

std::string datablock(const std::string& name, const std::ostringstream& rows) {
  return "$" + name + " << EOD\n" + rows.str() + "EOD\n";
}

}  // namespace

std::vector<fs::path> plotTrajectory(const fs::path& csv, const fs::path& outDir, PlotFormat format,
                                     const std::vector<RoutePoint>& route, double radius) {
  const auto columns = csvHeader(csv);
  if (columns.size() < 5 || columns[0] != "time_s" || columns[1] != "x_m" || columns[2] != "y_m")
    throw Error({csv.string(), 1},
                "not a trajectory CSV (expected time_s,x_m,y_m,z_m,joint…; see simulate --trajectory)");
  const fs::path path = outDir / ("path" + extension(format));
  const fs::path jointsFile = outDir / ("joints" + extension(format));
  // gnuplot reads the CSV for both plots: neither may replace it.
  for (const auto& plot : {path, jointsFile}) refuseOutputOverInput(plot, {csv});
  makeOutputFolder(outDir);
  const std::string common = terminal(format) + "set datafile separator ','\nset key autotitle columnhead\nset grid\n";
  std::ostringstream waypoints, labels;
  waypoints.precision(10);
  waypoints << "x,y,radius\n";  // a header: "autotitle columnhead" reads the first row as one
  for (std::size_t k = 0; k < route.size(); ++k) {
    waypoints << route[k].x << ',' << route[k].y << ',' << radius << '\n';  // the CSV's separator
    labels << "set label '" << k + 1 << "' at " << route[k].x << "," << route[k].y << " center front font 'sans,9'\n";
  }
  const std::string routePlot =
      route.empty() ? ""
                    : ", $ROUTE using 1:2:3 with circles lc rgb '#d62728' lw 1.5, $ROUTE using 1:2 with lines dt 2 "
                      "lc rgb '#d62728'";
  gnuplot(common + (route.empty() ? "" : datablock("ROUTE", waypoints) + labels.str()) +
              "set title 'Path of the robot''s centre on the floor'\nset xlabel 'x (m)'\nset ylabel 'y (m)'\n"
              "set size ratio -1\nunset key\n"
              "plot " +
              quoted(csv) +
              " using 2:3 with lines lw 2 lc rgb '#1f77b4', '' every ::1::1 using 2:3 with points pt 7 ps 1.5 lc rgb "
              "'#2ca02c'" +
              routePlot + "\n",
          path);
  std::ostringstream joints;
  joints << common
         << "set title 'Joint angles'\nset xlabel 'time (s)'\nset ylabel 'angle (degrees)'\nset yrange [-95:95]\n"
         << "set key outside right\nplot ";
  for (size_t c = 4; c < columns.size(); ++c)
    joints << (c > 4 ? ", " : "") << (c == 4 ? quoted(csv) : "''") << " using 1:" << c + 1 << " with lines title '"
           << columns[c].substr(0, columns[c].find('_')) << "'";
  joints << "\n";
  gnuplot(joints.str(), jointsFile);
  return {path, jointsFile};
}

fs::path plotFitness(const fs::path& runFolder, const fs::path& outDir, PlotFormat format) {
  const fs::path log = runFolder / "log.csv";
  if (!fs::exists(log)) throw Error({runFolder.string(), 0}, "not an evolution run folder (no log.csv)");
  const auto columns = csvHeader(log);
  if (columns.size() < 4 || columns[2] != "best_cm_s") throw Error({log.string(), 1}, "not an evolution log");
  makeOutputFolder(outDir);
  const fs::path out = outDir / ("fitness" + extension(format));
  gnuplot(
      terminal(format) +
          "set datafile separator ','\nset grid\nset title 'Evolution: speed per generation'\n"
          "set xlabel 'generation'\nset ylabel 'speed (cm/s)'\nset key top left\n"
          "plot " +
          quoted(log) +
          " using 1:3 with linespoints lw 2 pt 7 title 'best', '' using 1:4 with linespoints lw 2 pt 5 title 'mean'\n",
      out);
  return out;
}

fs::path plotBands(const std::vector<BandCurve>& curves, const std::string& title, const std::string& xLabel,
                   const std::string& yLabel, const fs::path& output) {
  std::string script = terminal(PlotFormat::Png), plot;
  for (std::size_t i = 0; i < curves.size(); ++i) {
    std::ostringstream rows;
    rows.precision(10);
    const BandCurve& c = curves[i];
    for (std::size_t k = 0; k < c.x.size(); ++k)
      rows << c.x[k] << ' ' << c.middle[k] << ' ' << c.low[k] << ' ' << c.high[k] << '\n';
    const std::string name = "C" + std::to_string(i), colour = std::to_string(i + 1);
    script += datablock(name, rows);
    plot += std::string(plot.empty() ? "plot " : ", ") + "$" + name +
            " using 1:3:4 with filledcurves fillstyle transparent solid 0.2 noborder lc " + colour + " notitle, $" +
            name + " using 1:2 with lines lw 2 lc " + colour + " title " + label(c.title);
  }
  gnuplot(script + "set grid\nset key bottom right\nset title " + label(title) + "\nset xlabel " + label(xLabel) +
              "\nset ylabel " + label(yLabel) + "\n" + plot + "\n",
          output);
  return output;
}

fs::path plotBoxes(const std::vector<BoxSample>& samples, const std::string& title, const std::string& yLabel,
                   const fs::path& output) {
  std::string script = terminal(PlotFormat::Png), plot, tics;
  std::ostringstream boxes;
  boxes.precision(10);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const BoxSample& b = samples[i];
    const std::string x = std::to_string(i + 1);
    boxes << x << ' ' << b.min << ' ' << b.q1 << ' ' << b.median << ' ' << b.q3 << ' ' << b.max << '\n';
    std::ostringstream rows;
    rows.precision(10);
    for (const double v : b.values) rows << x << ' ' << v << '\n';
    script += datablock("P" + std::to_string(i), rows);
    plot += ", $P" + std::to_string(i) + " using 1:2 with points pt 7 ps 0.6 lc 7 notitle";
    tics += std::string(tics.empty() ? "" : ", ") + label(b.title) + " " + x;
  }
  script += datablock("BOXES", boxes);
  gnuplot(script + "set grid ytics\nset boxwidth 0.4\nset xtics rotate by -30 left (" + tics + ")\nset xrange [0.5:" +
              std::to_string(samples.size() + 0.5) + "]\nset title " + label(title) + "\nset ylabel " + label(yLabel) +
              "\nset bmargin 8\nplot $BOXES using 1:3:2:6:5 with candlesticks whiskerbars lc 1 lw 1.5 notitle, "
              "$BOXES using 1:4:4:4:4 with candlesticks lc 1 lw 2.5 notitle" +
              plot + "\n",
          output);
  return output;
}

fs::path plotFront(const std::vector<FrontPoint>& front, const std::vector<FrontPoint>& population,
                   const std::string& title, const std::string& xLabel, const std::string& yLabel,
                   const fs::path& output) {
  std::ostringstream members, everyone, labels;
  members.precision(10);
  everyone.precision(10);
  for (std::size_t k = 0; k < front.size(); ++k) {
    members << front[k].x << ' ' << front[k].y << '\n';
    labels << "set label '" << k + 1 << "' at " << front[k].x << "," << front[k].y
           << " offset 0.6,0.6 front font 'sans,9'\n";
  }
  for (const FrontPoint& p : population) everyone << p.x << ' ' << p.y << '\n';
  gnuplot(terminal(PlotFormat::Png) + datablock("FRONT", members) + datablock("ALL", everyone) + labels.str() +
              "set grid\nset title " + label(title) + "\nset xlabel " + label(xLabel) + "\nset ylabel " +
              label(yLabel) +
              "\nplot $ALL using 1:2 with points pt 6 ps 0.8 lc rgb '#999999' title 'last population', "
              "$FRONT using 1:2 with linespoints pt 7 ps 1.2 lw 2 lc 1 title 'Pareto front'\n",
          output);
  return output;
}

fs::path plotHeatmap(const std::vector<HeatCell>& cells, std::pair<int, int> xRange, std::pair<int, int> yRange,
                     const std::string& title, const std::string& xLabel, const std::string& yLabel,
                     const std::string& valueLabel, const fs::path& output) {
  std::ostringstream data, labels;
  for (const HeatCell& c : cells) {
    data << c.x << " " << c.y << " " << c.value << "\n";
    std::ostringstream value;
    value.setf(std::ios::fixed);
    value.precision(1);
    value << c.value;
    labels << "set label '" << value.str() << "' at " << c.x << "," << c.y << " center front font 'sans,9'\n";
  }
  std::ostringstream script;
  script << terminal(PlotFormat::Png) << "set title " << label(title) << "\nset xlabel " << label(xLabel)
         << "\nset ylabel " << label(yLabel) << "\nset cblabel " << label(valueLabel) << "\n"
         << "set xrange [" << xRange.first - 0.5 << ":" << xRange.second + 0.5 << "]\n"
         << "set yrange [" << yRange.first - 0.5 << ":" << yRange.second + 0.5 << "]\n"
         << "set xtics 1\nset ytics 1\nset palette rgb 33,13,10\nset style fill solid 1.0 noborder\n"
         << labels.str() << "$cells << EOD\n"
         << data.str() << "EOD\n"
         << (cells.empty() ? "plot 1/0 notitle\n"
                           : "plot $cells using 1:2:(0.5):(0.5):3 with boxxyerror fillcolor palette notitle\n");
  gnuplot(script.str(), output);
  return output;
}

}  // namespace hormodular
