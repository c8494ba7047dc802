// Browser tests of replay.html: a planar, a spatial and the 9-DoF run, each page opened from
// file:// in Chromium (Debian's, driven by playwright-core). Run by scripts/test_browser.sh,
// which builds mm-sim and installs the browser and this folder's packages.
//
// Environment: MM_SIM (the mm-sim binary), MM_OUT (output folder of the runs), CHROMIUM
// (the browser, default /usr/bin/chromium).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { existsSync, readFileSync, statSync, writeFileSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { pathToFileURL } from 'node:url';
import { chromium } from 'playwright-core';

const ROOT = resolve(import.meta.dirname, '..', '..');
const MM_SIM = process.env.MM_SIM || join(ROOT, 'target', 'debug', 'mm-sim');
const OUT = process.env.MM_OUT || join(ROOT, 'target', 'browser-tests');
const CHROMIUM = process.env.CHROMIUM || '/usr/bin/chromium';

// Each run: the scenario, the times of the EE checks (fractions of the duration) and of
// the screenshot (s, clamped to the duration).
const CASES = [
  { name: 'fig5_13_wall_block', file: 'scenarios/fig5_13_wall_block.toml', shot: 1e9 },
  { name: 'e1_smooth', file: 'scenarios/e1_smooth.toml', shot: 27.0 },
  { name: 'ridgeback_ur10_wall_dynamic', file: 'scenarios/ridgeback_ur10_wall_dynamic.toml', shot: 9.0 },
];
const FRACTIONS = [0, 0.1234, 0.37, 0.5, 0.777, 0.9, 1];

let browser;

before(() => {
  assert.ok(existsSync(MM_SIM), `mm-sim binary ${MM_SIM} (build it first)`);
  assert.ok(existsSync(CHROMIUM), `browser ${CHROMIUM}`);
  for (const c of CASES) {
    execFileSync(MM_SIM, ['run', join(ROOT, c.file), '--out', OUT], { stdio: ['ignore', 'inherit', 'inherit'] });
  }
});

after(async () => {
  if (browser) await browser.close();
});

async function launch() {
  if (!browser) {
    browser = await chromium.launch({
      executablePath: CHROMIUM,
      args: ['--no-sandbox', '--disable-gpu', '--allow-file-access-from-files'],
    });
  }
  return browser;
}

/** trajectory.csv as { t: [], ee: [[x, y, z]] }. */
function readTrajectory(dir) {
  const lines = readFileSync(join(dir, 'trajectory.csv'), 'utf8').trimEnd().split('\n');
  const header = lines[0].split(',');
  const [it, ix, iy, iz] = ['t', 'ee_x', 'ee_y', 'ee_z'].map((c) => header.indexOf(c));
  const t = [];
  const ee = [];
  for (let k = 1; k < lines.length; k++) {
    const r = lines[k].split(',').map(Number);
    t.push(r[it]);
    ee.push([r[ix], r[iy], r[iz]]);
  }
  return { t, ee };
}

/** The EE of the CSV at time t, linearly interpolated between the two control steps. */
function eeAt(traj, t) {
  const { t: ts, ee } = traj;
  if (t <= ts[0]) return ee[0];
  const n = ts.length - 1;
  if (t >= ts[n]) return ee[n];
  let lo = 0;
  let hi = n;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (ts[mid] <= t) lo = mid;
    else hi = mid;
  }
  const s = (t - ts[lo]) / (ts[hi] - ts[lo]);
  return ee[lo].map((v, c) => v + s * (ee[hi][c] - v));
}

async function openPage(dir) {
  const b = await launch();
  const page = await b.newPage({ viewport: { width: 1400, height: 900 } });
  const problems = [];
  page.on('console', (m) => {
    if (m.type() === 'error' || m.type() === 'warning') problems.push(`${m.type()}: ${m.text()}`);
  });
  page.on('pageerror', (e) => problems.push(`pageerror: ${e.message}`));
  page.on('requestfailed', (r) => problems.push(`request failed: ${r.url()}`));
  const requests = [];
  page.on('request', (r) => requests.push(r.url()));
  await page.goto(pathToFileURL(join(dir, 'replay.html')).href);
  await page.waitForFunction(() => window.mmReplay && window.mmReplay.frames > 0);
  return { page, problems, requests };
}

for (const c of CASES) {
  test(`${c.name}: replay.html loads from file:// with no console error and no network`, async () => {
    const dir = join(OUT, c.name);
    const { page, problems, requests } = await openPage(dir);
    assert.deepEqual(problems, []);
    const pageUrl = pathToFileURL(join(dir, 'replay.html')).href;
    assert.deepEqual(requests.filter((u) => u !== pageUrl), [], 'the page loads nothing else');
    const d = await page.evaluate(() => ({ duration: mmReplay.duration, frames: mmReplay.frames }));
    const summary = JSON.parse(readFileSync(join(dir, 'summary.json'), 'utf8'));
    assert.ok(Math.abs(d.duration - (summary.steps - 1) * (summary.duration_s / summary.steps)) < 1e-6, JSON.stringify(d));
    assert.equal(await page.textContent('#title'), c.name);
    await page.close();
  });

  test(`${c.name}: seek(t) draws the EE within 1 mm of trajectory.csv`, async () => {
    const dir = join(OUT, c.name);
    const traj = readTrajectory(dir);
    const { page, problems } = await openPage(dir);
    const duration = await page.evaluate(() => mmReplay.duration);
    for (const f of FRACTIONS) {
      const t = f * duration;
      const drawn = await page.evaluate((t) => {
        mmReplay.seek(t);
        return { t: mmReplay.time(), ee: mmReplay.ee() };
      }, t);
      assert.ok(Math.abs(drawn.t - t) < 1e-9, `time ${drawn.t} after seek(${t})`);
      const want = eeAt(traj, t);
      const dist = Math.hypot(...drawn.ee.map((v, k) => v - want[k]));
      assert.ok(dist < 1e-3, `t = ${t}: drawn EE ${drawn.ee} vs csv ${want} (${dist} m)`);
    }
    assert.deepEqual(problems, []);
    await page.close();
  });

  test(`${c.name}: play advances time, slider and keyboard work; screenshot replay.png`, async () => {
    const dir = join(OUT, c.name);
    const { page, problems } = await openPage(dir);
    const { duration, times } = await page.evaluate(() => ({ duration: mmReplay.duration, times: mmReplay.frameTimes() }));
    // Play (button) at 2x for ~0.6 s of wall-clock time, then pause (space).
    await page.evaluate(() => mmReplay.seek(0));
    await page.keyboard.press('+');
    assert.equal(await page.evaluate(() => mmReplay.speed), 2);
    await page.click('#play');
    assert.equal(await page.evaluate(() => mmReplay.playing), true);
    await page.waitForTimeout(600);
    await page.keyboard.press(' ');
    const played = await page.evaluate(() => ({ t: mmReplay.time(), playing: mmReplay.playing }));
    assert.equal(played.playing, false, 'space pauses');
    assert.ok(played.t > 0.3 && played.t < Math.min(duration, 6), `played to ${played.t} s`);
    await page.keyboard.press('-');
    await page.keyboard.press('-');
    assert.equal(await page.evaluate(() => mmReplay.speed), 0.5);
    // Slider: a click at a quarter of its track seeks to about a quarter of the run.
    const box = await page.locator('#slider').boundingBox();
    await page.mouse.click(box.x + 0.25 * box.width, box.y + box.height / 2);
    const ts = await page.evaluate(() => mmReplay.time());
    assert.ok(Math.abs(ts - 0.25 * duration) < 0.05 * duration, `slider at 1/4 gave ${ts} of ${duration}`);
    // Frame stepping with the arrow keys.
    const k = Math.floor(times.length / 3);
    await page.evaluate((t) => mmReplay.seek(t), times[k]);
    await page.keyboard.press('ArrowRight');
    assert.equal(await page.evaluate(() => mmReplay.time()), times[k + 1]);
    await page.keyboard.press('ArrowLeft');
    await page.keyboard.press('ArrowLeft');
    assert.equal(await page.evaluate(() => mmReplay.time()), times[k - 1]);
    assert.equal(await page.evaluate(() => mmReplay.frame()), k - 1);
    await page.keyboard.press('End');
    assert.equal(await page.evaluate(() => mmReplay.time()), duration);
    await page.keyboard.press('Home');
    assert.equal(await page.evaluate(() => mmReplay.time()), 0);
    // The screenshot.
    await page.evaluate((t) => mmReplay.seek(t), Math.min(c.shot, duration));
    const png = join(dir, 'replay.png');
    await page.screenshot({ path: png, fullPage: true });
    assert.ok(statSync(png).size > 20000, 'a non-trivial screenshot');
    assert.deepEqual(problems, []);
    await page.close();
  });
}

// Hostile strings and odd summaries: a copy of the first run whose description (in its
// scenario.toml) and summary name hold markup, whose summary numbers are null or strings,
// rebuilt by `mm-sim replay`: the page draws, no injected script runs, the console stays
// clean, and the odd numbers show as "–".
test('hostile strings and non-numbers in the run folder: the page draws, no script runs', async () => {
  const src = join(OUT, CASES[0].name);
  const dir = join(OUT, 'hostile');
  execFileSync('rm', ['-rf', dir]);
  execFileSync('cp', ['-r', src, dir]);
  const evil = '<!--<script>window.pwned = 1</script><img src=x onerror="window.pwned = 2">';
  const tomlPath = join(dir, 'scenario.toml');
  const toml = readFileSync(tomlPath, 'utf8').replace(/^description = .*$/m, `description = ${JSON.stringify(evil)}`);
  writeFileSync(tomlPath, toml);
  const summaryPath = join(dir, 'summary.json');
  const summary = JSON.parse(readFileSync(summaryPath, 'utf8'));
  summary.name = evil;
  summary.force_final_n = '12';
  summary.ee_rms_error_free_m = null;
  writeFileSync(summaryPath, JSON.stringify(summary));
  execFileSync(MM_SIM, ['replay', dir], { stdio: ['ignore', 'ignore', 'inherit'] });
  const { page, problems } = await openPage(dir);
  assert.deepEqual(problems, []);
  assert.equal(await page.evaluate(() => window.pwned), undefined, 'an injected script ran');
  assert.equal(await page.textContent('#title'), evil);
  assert.ok((await page.textContent('#desc')).startsWith(evil));
  const text = await page.textContent('#summary');
  assert.ok(text.includes('final |f|: – N'), text);
  assert.ok(text.includes('free-space RMS error: – mm'), text);
  await page.close();
});

test('the speed menu gives the focus back, the controls wrap at 420 px, the views have a legend', async () => {
  const dir = join(OUT, CASES[0].name);
  const { page, problems } = await openPage(dir);
  await page.selectOption('#speed', '2');
  assert.equal(await page.evaluate(() => mmReplay.speed), 2);
  assert.notEqual(await page.evaluate(() => document.activeElement && document.activeElement.id), 'speed');
  await page.keyboard.press(' ');
  assert.equal(await page.evaluate(() => mmReplay.playing), true, 'space works after the menu');
  await page.keyboard.press(' ');
  const legend = await page.textContent('#views .legend');
  assert.ok(legend.includes('end-effector path') && legend.includes('reference'), legend);
  const charts = await page.textContent('#charts');
  assert.ok(charts.includes('t (s)'));
  // The measured force beside the true one: its own line in the force chart, in the readout.
  assert.ok(charts.includes('|f| (measured)') && charts.includes('|f| (true)'), charts);
  const measuredPath = await page.evaluate(() => {
    const items = [...document.querySelectorAll('#charts .legend span')].map((s) => s.textContent);
    return items.some((t) => t.includes('measured'));
  });
  assert.ok(measuredPath, 'the legend names the measured force');
  assert.ok((await page.textContent('#readout')).includes('measured'));
  // The joint-space charts: hidden until switched on, then q, v and the command per joint.
  assert.equal(await page.isVisible('#joints'), false);
  await page.check('#joint-space');
  assert.equal(await page.isVisible('#joints'), true);
  const joints = await page.evaluate(() => [...document.querySelectorAll('#joints .card h2')].map((h) => h.textContent));
  assert.deepEqual(joints, ['joint positions q (rad, m)', 'joint velocities v (rad/s, m/s)', 'command tau (N·m, N)']);
  const jointLegend = await page.textContent('#joints');
  assert.ok(['q0', 'q1', 'q2', 'v2', 'tau2'].every((s) => jointLegend.includes(s)), jointLegend);
  const drawn = await page.evaluate(() => [...document.querySelectorAll('#joints path')].filter((p) => (p.getAttribute('d') || '').length > 100).length);
  assert.ok(drawn >= 9, `${drawn} joint lines drawn`);
  await page.keyboard.press(' ');
  assert.equal(await page.evaluate(() => mmReplay.playing), true, 'space plays after the switch');
  await page.keyboard.press(' ');
  await page.uncheck('#joint-space');
  assert.equal(await page.isVisible('#joints'), false);
  await page.setViewportSize({ width: 420, height: 800 });
  const overflow = await page.evaluate(() => {
    const c = document.getElementById('controls');
    return c.scrollWidth - c.clientWidth;
  });
  assert.ok(overflow <= 0, `the controls overflow by ${overflow} px at 420 px`);
  assert.deepEqual(problems, []);
  await page.close();
});
