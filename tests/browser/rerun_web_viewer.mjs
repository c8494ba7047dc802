// The Rerun web viewer, served locally by `rerun --serve-web recording.rrd`, renders a
// recording of mm-sim in headless Chromium (scripts/test_rerun.sh starts the server).
//
//   node rerun_web_viewer.mjs VIEWER_URL SCREENSHOT.png DURATION_S
//
// Checks, through the viewer's own JavaScript API (its `WebHandle`):
// * the viewer starts without panicking and opens a recording;
// * its active timeline is `sim_time` and spans the run: [0, DURATION_S − control_dt];
// * seeking to the end of the run, the screenshot is not blank (many distinct colours) and
//   its 3-D view (the left half) shows the robot's links and base box (pixels of the orange
//   and the green that only mm-sim's data has).
// Every request that leaves the machine (the page links web fonts) is refused: the viewer
// must work from localhost alone.
import { chromium } from "playwright-core";

const [url, shotPath, durationArg] = process.argv.slice(2);
if (!url || !shotPath || !durationArg) {
  console.error("usage: node rerun_web_viewer.mjs VIEWER_URL SCREENSHOT.png DURATION_S");
  process.exit(2);
}
const duration = Number(durationArg);
const executablePath = process.env.CHROMIUM || "/usr/bin/chromium";

function fail(msg) {
  console.error(`web viewer: FAIL: ${msg}`);
  process.exitCode = 1;
}

const browser = await chromium.launch({
  executablePath,
  args: ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist"],
});
let passed = 0;
let failed = 0;
const check = (ok, what) => {
  if (ok) {
    passed += 1;
    console.log(`ok: ${what}`);
  } else {
    failed += 1;
    fail(what);
  }
};
try {
  const page = await browser.newPage({ viewport: { width: 1600, height: 900 } });
  const local = /^(https?|wss?):\/\/(127\.0\.0\.1|localhost|\[::1\])(:\d+)?\//;
  const refused = [];
  await page.route("**/*", (route) => {
    const u = route.request().url();
    if (local.test(u) || u.startsWith("data:") || u.startsWith("blob:")) return route.continue();
    refused.push(u);
    return route.abort();
  });
  // The page keeps the viewer's WebHandle in a local variable: expose it to the test as
  // `window.__mmHandle` by wrapping `WebHandle.prototype.start` after re_viewer.js ran.
  await page.route(/\/re_viewer\.js(\?.*)?$/, async (route) => {
    const response = await route.fetch();
    const body =
      (await response.text()) +
      `\n;(() => { const P = wasm_bindgen.WebHandle.prototype, start = P.start;
         P.start = function (canvas) { window.__mmHandle = this; return start.call(this, canvas); }; })();\n`;
    await route.fulfill({ response, body });
  });
  const errors = [];
  page.on("pageerror", (e) => errors.push(String(e)));
  page.on("console", (m) => {
    if (m.type() === "error") errors.push(m.text());
  });
  await page.goto(url, { waitUntil: "load", timeout: 120_000 });
  // The wasm bundle (~40 MB) compiles, then the app connects to the gRPC server and streams
  // the recording in: wait for a recording with our timeline, loaded to the run's end.
  const state = (endS) => {
    const h = window.__mmHandle;
    if (!h) return null;
    if (h.has_panicked()) return { panic: h.panic_message() };
    const id = h.get_active_recording_id();
    if (!id) return null;
    const timeline = h.get_active_timeline(id);
    const range = timeline === "sim_time" ? h.get_timeline_time_range(id, "sim_time") : null;
    const loaded = range && Number(range.max) / 1e9 > endS;
    return { id, timeline, range, loaded };
  };
  let info;
  try {
    info = await page
      .waitForFunction(
        ([fn, endS]) => {
          const s = eval(fn)(endS);
          return s && (s.panic || s.loaded) ? s : null;
        },
        [state.toString(), duration - 0.1],
        { timeout: 180_000, polling: 500 },
      )
      .then((h) => h.jsonValue());
  } catch (e) {
    const last = await page.evaluate(([fn, endS]) => eval(fn)(endS), [state.toString(), duration - 0.1]);
    throw new Error(`the viewer did not load the recording to its end: ${JSON.stringify(last)} (${e})`);
  }
  check(!info.panic, `viewer did not panic${info.panic ? ": " + info.panic : ""}`);
  if (!info.panic) {
    const { min, max } = info.range;
    console.log(`recording ${info.id}: timeline ${info.timeline}, range ${JSON.stringify(info.range)}`);
    // Durations are in nanoseconds in the viewer's API (numbers or strings).
    const lo = Number(min) / 1e9;
    const hi = Number(max) / 1e9;
    check(Math.abs(lo) < 1e-9, `sim_time starts at 0 s (got ${lo})`);
    check(hi > duration - 0.1 && hi <= duration, `sim_time ends at the run's last step (got ${hi} s, duration ${duration} s)`);
    await page.evaluate(
      ([id, t]) => {
        window.__mmHandle.set_playing(id, false);
        window.__mmHandle.set_time_for_timeline(id, "sim_time", t);
      },
      [info.id, Number(max)],
    );
  }
  // Let the viewer lay out and render its views (software GL is slow).
  await page.waitForTimeout(8000);
  const png = await page.screenshot({ path: shotPath });
  // Pixel statistics of the screenshot, computed by the browser from the PNG.
  const stats = await page.evaluate(async (b64) => {
    const img = new Image();
    img.src = "data:image/png;base64," + b64;
    await img.decode();
    const c = document.createElement("canvas");
    c.width = img.width;
    c.height = img.height;
    const ctx = c.getContext("2d");
    ctx.drawImage(img, 0, 0);
    const d = ctx.getImageData(0, 0, c.width, c.height).data;
    const colours = new Set();
    let links = 0;
    let base = 0;
    for (let i = 0; i < d.length; i += 4) {
      const [r, g, b] = [d[i], d[i + 1], d[i + 2]];
      colours.add((r << 16) | (g << 8) | b);
      // The 3-D view is the left part of the layout (the plots are on the right).
      const x = (i / 4) % c.width;
      if (x > 0.5 * c.width) continue;
      // Colours only mm-sim's data has: the links' orange (245, 150, 30) and the base box's
      // green (40, 150, 110), shaded.
      if (r > 180 && g > 0.45 * r && g < 0.75 * r && b < 0.35 * r) links += 1;
      if (g > 110 && g > 2.2 * r && b > 0.55 * g && b < 0.9 * g) base += 1;
    }
    return { width: c.width, height: c.height, colours: colours.size, links, base };
  }, png.toString("base64"));
  console.log(`screenshot ${shotPath}: ${JSON.stringify(stats)}`);
  check(stats.colours > 200, `screenshot is not blank (${stats.colours} distinct colours)`);
  check(stats.links > 500, `robot links drawn in the 3-D view (${stats.links} orange pixels)`);
  check(stats.base > 500, `base box drawn in the 3-D view (${stats.base} green pixels)`);
  const fatal = errors.filter((e) => /panic|RuntimeError|unreachable/i.test(e));
  check(fatal.length === 0, `no fatal console error${fatal.length ? ": " + fatal[0] : ""}`);
  if (refused.length) console.log(`refused ${refused.length} non-local request(s), e.g. ${refused[0]}`);
} catch (e) {
  failed += 1;
  fail(String(e));
} finally {
  await browser.close();
}
console.log(`viewer: ${passed} passed, ${failed} failed`);
process.exitCode = failed ? 1 : 0;
