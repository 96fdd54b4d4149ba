// The viewer in a real browser: writes the synthetic episode of tests/app/viewer_fixture.hpp,
// loads it in headless Chromium with software WebGL and checks what the page built and drew:
// the ready marker, no script or console errors, the decoded point count; with WebGL, that the
// canvas is not blank, that each object's pixels have draw.hpp's colour of its uncertainty where
// the page says the object lands, that the push arrow is there, that changing the step changes
// the picture, and that a click on an object names it (#pick=x,y). Exit 77 (ctest SKIP_RETURN_CODE) when no Chromium is installed.
// With --page it checks a page a program wrote (the demo's) against the data the page embeds.
//   viewer_browser [work-dir]                  $CLUTTEREST_CHROMIUM picks the browser
//   viewer_browser --page viewer.html [work-dir]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "clutterest_app/draw.hpp"
#include "clutterest_app/png.hpp"
#include "viewer_fixture.hpp"  // tests/app

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

int failures = 0;
void check(bool ok, const std::string& what) {
  std::printf("%s: %s\n", ok ? "ok  " : "FAIL", what.c_str());
  if (!ok) ++failures;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string find_browser() {
  if (const char* b = std::getenv("CLUTTEREST_CHROMIUM"); b && *b) return fs::exists(b) ? b : "";
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/bin");
  std::vector<std::string> ds;
  for (std::string d; std::getline(dirs, d, ':');) ds.push_back(d);
  for (const char* name : {"chromium-headless-shell", "chromium", "chromium-browser", "google-chrome"})
    for (const std::string& d : ds)
      if (fs::exists(fs::path(d) / name)) return (fs::path(d) / name).string();
  return "";
}

/// The value of attribute `name` of <body> in the dumped DOM ("" when absent), entities decoded.
std::string body_attr(const std::string& dom, const std::string& name) {
  const std::size_t b = dom.find("<body");
  if (b == std::string::npos) return "";
  const std::size_t end = dom.find('>', b);
  const std::size_t a = dom.find(" " + name + "=\"", b);
  if (a == std::string::npos || a > end) return "";
  const std::size_t v = a + name.size() + 3, e = dom.find('"', v);
  std::string s = dom.substr(v, e - v), out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '&') {
      out += s[i];
      continue;
    }
    const std::size_t semi = s.find(';', i);
    const std::string ent = s.substr(i + 1, semi - i - 1);
    out += ent == "quot" ? '"' : ent == "amp" ? '&' : ent == "lt" ? '<' : ent == "gt" ? '>' : '?';
    i = semi;
  }
  return out;
}

struct Run {
  std::string browser, url;
  fs::path dir;
  int run(const std::string& what, const std::string& hash, const std::string& out_flag, const fs::path& log) const {
    const std::string cmd =
        "timeout 90 '" + browser +
        "' --headless --no-sandbox --disable-gpu-sandbox --use-angle=swiftshader "
        "--enable-unsafe-swiftshader --enable-logging=stderr --v=0 --hide-scrollbars --window-size=900,600 "
        "--virtual-time-budget=5000 --user-data-dir='" +
        (dir / "profile").string() + "' " + out_flag + " '" + url + hash + "' 2> '" + log.string() + "'";
    std::printf("%s: %s\n", what.c_str(), cmd.c_str());
    return std::system(cmd.c_str());
  }
};

/// Lines of the browser's log that report a script error.
std::vector<std::string> console_errors(const fs::path& log) {
  std::vector<std::string> bad;
  std::stringstream s(read_text(log));
  for (std::string line; std::getline(s, line);)
    if (line.find("CONSOLE") != std::string::npos &&
        (line.find("Uncaught") != std::string::npos || line.find("Error") != std::string::npos))
      bad.push_back(line);
  return bad;
}

/// A pixel within `radius` of (x, y) for which `ok(pixel)`.
template <class Ok>
bool pixel_near(const clutterest::ColorImage& img, int x, int y, int radius, Ok ok) {
  for (int v = y - radius; v <= y + radius; ++v)
    for (int u = x - radius; u <= x + radius; ++u)
      if (img.contains(u, v) && ok(img(u, v))) return true;
  return false;
}
/// ... within `tol` per channel of `c`.
bool colour_near(const clutterest::ColorImage& img, int x, int y, int radius, clutterest::Rgb c, int tol) {
  return pixel_near(img, x, y, radius, [&](clutterest::Rgb p) {
    return std::abs(p.r - c.r) <= tol && std::abs(p.g - c.g) <= tol && std::abs(p.b - c.b) <= tol;
  });
}

/// A colour of draw.hpp's colormap for some u in [lo, hi], within `tol` per channel.
bool colormap_colour(clutterest::Rgb p, double lo, double hi, int tol) {
  for (int i = 0; i <= 64; ++i) {
    const clutterest::Rgb c = clutterest_app::colormap(static_cast<float>(lo + (hi - lo) * i / 64.0));
    if (std::abs(p.r - c.r) <= tol && std::abs(p.g - c.g) <= tol && std::abs(p.b - c.b) <= tol) return true;
  }
  return false;
}

/// --page: a page a program wrote (the demo's), checked against its own embedded data: the
/// ready marker, no errors, a drawn canvas that changes between the first and the last step, the
/// push arrow where the first push lies, and near each estimate's centroid the colour of that
/// estimate's fused uncertainties (the range of its points; a nearer object may cover a few).
int check_page(const std::string& browser, const fs::path& page, const fs::path& dir) {
  const json data = clutterest_app::read_viewer_data(read_text(page));
  const std::size_t steps = data["steps"].size(), objects = data["objects"].size(), last = steps - 1;
  const Run r{browser, "file://" + fs::absolute(page).string(), dir};
  r.run("dom", "#step=0", "--dump-dom > '" + (dir / "page0.html").string() + "'", dir / "page0.log");
  const std::string dom = read_text(dir / "page0.html");
  const std::string ready = std::to_string(objects) + " objects, " + std::to_string(steps) + " steps";
  check(body_attr(dom, "data-ready") == ready,
        "ready marker '" + body_attr(dom, "data-ready") + "', want '" + ready + "'");
  check(body_attr(dom, "data-errors").empty(), "no script errors: '" + body_attr(dom, "data-errors") + "'");
  const std::vector<std::string> bad = console_errors(dir / "page0.log");
  check(bad.empty(), "no console errors" + (bad.empty() ? "" : ": " + bad.front()));
  std::printf("load time of the page: %s ms\n", body_attr(dom, "data-load-ms").c_str());
  if (body_attr(dom, "data-webgl") != "ok") {
    std::printf("note: WebGL unavailable in this browser (%s): only the data part is checked\n",
                body_attr(dom, "data-webgl").c_str());
    return failures == 0 ? 0 : 1;
  }
  const std::string at_last = "#step=" + std::to_string(last);
  r.run("shot", "#step=0", "--screenshot='" + (dir / "page_first.png").string() + "'", dir / "shot_first.log");
  r.run("shot", at_last, "--screenshot='" + (dir / "page_last.png").string() + "'", dir / "shot_last.log");
  r.run("shot", "#step=0&layers=shape", "--screenshot='" + (dir / "page_shape.png").string() + "'",
        dir / "shot_shape.log");
  r.run("dom", "#step=0&layers=shape", "--dump-dom > '" + (dir / "page_shape.html").string() + "'",
        dir / "page_shape.log");
  r.run("shot", "#step=0&layers=push", "--screenshot='" + (dir / "page_push.png").string() + "'",
        dir / "shot_push.log");
  for (const char* f : {"page_first.png", "page_last.png", "page_shape.png", "page_push.png"})
    if (!fs::exists(dir / f)) {
      check(false, std::string("screenshot ") + f + " written");
      return 1;
    }
  const clutterest::ColorImage first = clutterest_app::read_png_rgb((dir / "page_first.png").string());
  const clutterest::ColorImage end = clutterest_app::read_png_rgb((dir / "page_last.png").string());
  const clutterest::Rgb background{0x20, 0x24, 0x2a};
  std::size_t drawn = 0, changed = 0;
  for (std::size_t i = 0; i < first.data.size() && i < end.data.size(); ++i) {
    const clutterest::Rgb a = first.data[i], b = end.data[i];
    drawn += a.r != background.r || a.g != background.g || a.b != background.b;
    changed += a.r != b.r || a.g != b.g || a.b != b.b;
  }
  check(drawn > first.data.size() / 20, "canvas not blank: " + std::to_string(drawn) + " drawn pixels");
  check(last == 0 || changed > 500, "the last step differs from step 0: " + std::to_string(changed) + " pixels");
  const json probe = json::parse(body_attr(read_text(dir / "page_shape.html"), "data-probe"));
  const json& st0 = data["steps"][0];
  if (st0.contains("push")) {
    const clutterest::ColorImage img = clutterest_app::read_png_rgb((dir / "page_push.png").string());
    // Three points along the arrow (10, 50, 90 %): the page's panels may cover one or two of them.
    bool red = false;
    std::string where;
    for (const json& pt : probe.at("push_points")) {
      const int x = pt[0], y = pt[1];
      red = red ||
            pixel_near(img, x, y, 3, [](clutterest::Rgb p) { return p.r >= 120 && p.r > 2 * p.g && p.r > 2 * p.b; });
      where += " (" + std::to_string(x) + ", " + std::to_string(y) + ")";
    }
    check(red, "the first push's arrow at one of" + where);
  }
  const clutterest::ColorImage shapes = clutterest_app::read_png_rgb((dir / "page_shape.png").string());
  std::size_t probed = 0, coloured = 0;
  for (std::size_t e = 0; e < st0["estimates"].size(); ++e) {
    const json& est = st0["estimates"][e];
    if (probe["estimates"][e].is_null() || est["shape_u"].get<int>() < 0) continue;
    const std::vector<std::uint8_t> u =
        clutterest_app::base64_decode(data["blobs"][est["shape_u"].get<int>()].get<std::string>());
    if (u.empty()) continue;
    const auto range = std::minmax_element(u.begin(), u.end());  // no structured binding: lambdas below read it
    const double lo = *range.first / 255.0, hi = *range.second / 255.0;
    const int x = probe["estimates"][e][0], y = probe["estimates"][e][1];
    if (x < 0 || y < 0 || x >= shapes.width || y >= shapes.height) continue;
    ++probed;
    coloured += pixel_near(shapes, x, y, 3, [&](clutterest::Rgb p) { return colormap_colour(p, lo, hi, 12); });
  }
  check(probed > 0 && coloured * 4 >= probed * 3,
        "estimates drawn in their uncertainties' colours at their centroids: " + std::to_string(coloured) + " of " +
            std::to_string(probed));
  std::printf("%s\n", failures == 0 ? "all passed" : (std::to_string(failures) + " failed").c_str());
  return failures == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string browser = find_browser();
  if (browser.empty()) {
    std::printf(
        "SKIP: no Chromium found (install chromium-headless-shell: scripts/install-deps; or set CLUTTEREST_CHROMIUM "
        "to an existing browser)\n");
    return 77;
  }
  const bool page_mode = argc > 2 && std::string(argv[1]) == "--page";
  const fs::path dir = argc > (page_mode ? 3 : 1) ? fs::path(argv[page_mode ? 3 : 1])
                                                  : fs::temp_directory_path() / "clutterest_viewer_browser";
  fs::remove_all(dir);
  fs::create_directories(dir);
  if (page_mode) return check_page(browser, argv[2], dir);
  const viewer_fixture::Episode ep = viewer_fixture::make_episode(3, 3, 800);
  const clutterest_app::ViewerFiles files = clutterest_app::write_viewer((dir / "episode").string(), ep.view());
  check(files.warning.empty(), "three.js copied beside the page " + files.warning);
  const Run r{browser, "file://" + fs::absolute(files.html).string(), dir};

  // The DOM after the scripts ran, at step 0 and at the last step.
  r.run("dom", "#step=0", "--dump-dom > '" + (dir / "dom0.html").string() + "'", dir / "dom0.log");
  const std::string dom = read_text(dir / "dom0.html");
  check(body_attr(dom, "data-ready") == "3 objects, 3 steps", "ready marker: '" + body_attr(dom, "data-ready") + "'");
  check(body_attr(dom, "data-errors").empty(), "no script errors: '" + body_attr(dom, "data-errors") + "'");
  check(body_attr(dom, "data-points") == "2400", "decoded shape points at step 0: " + body_attr(dom, "data-points"));
  const std::vector<std::string> bad = console_errors(dir / "dom0.log");
  check(bad.empty(), "no console errors" + (bad.empty() ? "" : ": " + bad.front()));
  const std::string webgl = body_attr(dom, "data-webgl");
  if (webgl != "ok") {
    std::printf("note: WebGL unavailable in this browser (%s): only the data part is checked\n", webgl.c_str());
    return failures == 0 ? 0 : 1;
  }
  r.run("dom", "#step=2", "--dump-dom > '" + (dir / "dom2.html").string() + "'", dir / "dom2.log");
  const std::string dom2 = read_text(dir / "dom2.html");
  check(body_attr(dom2, "data-step") == "2", "step 2 from the address: " + body_attr(dom2, "data-step"));

  // Pixels: only the completed shapes and the push arrow drawn.
  const std::string layers = "&layers=shape,push";
  r.run("shot", "#step=0" + layers, "--screenshot='" + (dir / "step0.png").string() + "'", dir / "shot0.log");
  r.run("shot", "#step=2" + layers, "--screenshot='" + (dir / "step2.png").string() + "'", dir / "shot2.log");
  r.run("dom", "#step=0" + layers, "--dump-dom > '" + (dir / "dom0s.html").string() + "'", dir / "dom0s.log");
  r.run("dom", "#step=2" + layers, "--dump-dom > '" + (dir / "dom2s.html").string() + "'", dir / "dom2s.log");
  if (!fs::exists(dir / "step0.png") || !fs::exists(dir / "step2.png")) {
    check(false, "screenshots written");
    return 1;
  }
  const clutterest::ColorImage s0 = clutterest_app::read_png_rgb((dir / "step0.png").string());
  const clutterest::ColorImage s2 = clutterest_app::read_png_rgb((dir / "step2.png").string());
  const clutterest::Rgb background{0x20, 0x24, 0x2a};
  std::size_t drawn = 0, changed = 0;
  for (std::size_t i = 0; i < s0.data.size() && i < s2.data.size(); ++i) {
    const clutterest::Rgb a = s0.data[i], b = s2.data[i];
    drawn += a.r != background.r || a.g != background.g || a.b != background.b;
    changed += a.r != b.r || a.g != b.g || a.b != b.b;
  }
  check(drawn > s0.data.size() / 100, "canvas not blank: " + std::to_string(drawn) + " drawn pixels");
  check(changed > 200, "step 2 differs from step 0: " + std::to_string(changed) + " pixels");
  for (int step : {0, 2}) {
    const json probe = json::parse(body_attr(read_text(dir / (step == 0 ? "dom0s.html" : "dom2s.html")), "data-probe"));
    const clutterest::ColorImage& img = step == 0 ? s0 : s2;
    for (std::size_t e = 0; e < 3; ++e) {
      const int x = probe["estimates"][e][0], y = probe["estimates"][e][1];
      const clutterest::Rgb want = clutterest_app::colormap(viewer_fixture::object_u(static_cast<int>(e)));
      check(colour_near(img, x, y, 4, want, 12),
            "step " + std::to_string(step) + ", object " + std::to_string(e) +
                ": colour of u = " + std::to_string(viewer_fixture::object_u(static_cast<int>(e))) + " at (" +
                std::to_string(x) + ", " + std::to_string(y) + ")");
    }
    if (step == 0) {
      const int x = probe["push"][0], y = probe["push"][1];
      // The arrow is a 1-pixel red line (0xff2020), antialiased over the table.
      const bool red =
          pixel_near(img, x, y, 3, [](clutterest::Rgb p) { return p.r >= 120 && p.r > 2 * p.g && p.r > 2 * p.b; });
      check(red, "push arrow at (" + std::to_string(x) + ", " + std::to_string(y) + ")");
    } else {
      check(!probe.contains("push"), "no push at the last step");
    }
  }
  // Picking: a click on object 1's probe point names it, with its visible fraction and CDs.
  {
    const json probe = json::parse(body_attr(read_text(dir / "dom0s.html"), "data-probe"));
    const std::string at =
        std::to_string(probe["estimates"][1][0].get<int>()) + "," + std::to_string(probe["estimates"][1][1].get<int>());
    r.run("pick", "#step=0" + layers + "&pick=" + at, "--dump-dom > '" + (dir / "pick.html").string() + "'",
          dir / "pick.log");
    const std::string picked = body_attr(read_text(dir / "pick.html"), "data-picked");
    check(picked.find("object 1 box_1") != std::string::npos &&
              picked.find("visible fraction 0.50") != std::string::npos &&
              picked.find("uncertainty 0.500") != std::string::npos &&
              picked.find("CD before 5.00 mm, after 4.00 mm") != std::string::npos,
          "a click at (" + at + ") picks object 1: '" + picked + "'");
  }
  std::printf("load time of the page: %s ms\n", body_attr(dom, "data-load-ms").c_str());
  std::printf("%s\n", failures == 0 ? "all passed" : (std::to_string(failures) + " failed").c_str());
  return failures == 0 ? 0 : 1;
}
