// report.html in a real browser, as a person sees it (see report_in_browser.sh):
//  1. a fixture campaign (2 scenes × 3 planners × 2 seeds) written as voxplore-sim writes its
//     run folders, and `voxplore-sim --no-plot report` over it;
//  2. the page opened from file:// in headless chromium: nothing but the page is fetched, no
//     script error; the four tables are visible with their headers and row counts; the six
//     SVG figures render (non-empty boxes, one band per planner);
//  3. a click on a numeric header sorts the rows (numbers numerically, "–" last), a second
//     click reverses them;
//  4. without JavaScript the same tables and figures are there;
//  5. a full-page screenshot, WORK_DIR/report.png.
//
//   node report_in_browser.mjs VOXPLORE_SIM CHROMIUM WORK_DIR
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';
import { chromium } from 'playwright-core';

const [sim, chromiumPath, work] = process.argv.slice(2);
let failures = 0;
function check(ok, what) {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  if (!ok) failures += 1;
}

// 1. The fixture: coverage values distinct and out of order, two runs without a reconstruction.
const scenes = ['maze', 'offices_a'];
const planners = ['classic', 'rapid', 'splat'];
const coverage = [0.91, 0.97, 0.85, 0.99, 0.88, 0.93, 0.95, 0.80, 0.90, 0.96, 0.87, 0.98];
const unscored = new Set([3, 8]);
const runDirs = [];
let k = 0;
for (const scene of scenes) {
  for (const planner of planners) {
    for (const seed of [1, 2]) {
      const dir = path.join(work, 'campaign', scene, planner, `s${seed}`);
      fs.mkdirSync(dir, { recursive: true });
      const end = 200 + 50 * (k % 4);
      const final = 500 + 37 * k;
      const t95 = coverage[k] >= 0.95 ? 100 + 10 * k : null;
      const summary = {
        scene, planner, seed, deterministic: true, time_budget_s: 400, sim_duration_s: end,
        end_reason: k === 5 ? 'collision' : 'time budget', explored_m3: final, observable_m3: 1000,
        observed_m3: 1000 * coverage[k], coverage: coverage[k], time_to_90_s: coverage[k] >= 0.9 ? 50 + k : null,
        time_to_95_s: t95, time_to_99_s: null, distance_flown_m: 100, collisions: k === 5 ? 1 : 0,
      };
      if (!unscored.has(k)) summary.reconstruction = { precision: 0.9, recall: 0.9, fscore: 0.80 + 0.015 * k, rmse_m: 0.02 + 0.001 * k };
      fs.writeFileSync(path.join(dir, 'summary.json'), JSON.stringify(summary, null, 2) + '\n');
      fs.writeFileSync(path.join(dir, 'volume.csv'),
        `t_s,explored_m3,observed_m3,distance_flown_m\n0,0,0,0\n${end / 2},${0.8 * final},${0.8 * final},50\n${end},${final},${final},100\n`);
      if (!unscored.has(k))
        fs.writeFileSync(path.join(dir, 'recall.csv'), `t_s,recall,reconstructed_points\n0,0,0\n${end / 2},0.6,100\n${end},0.9,200\n`);
      runDirs.push(dir);
      k += 1;
    }
  }
}
const out = path.join(work, 'campaign', 'report');
try {
  execFileSync(sim, ['--no-plot', 'report', '--out', out, ...runDirs], { stdio: ['ignore', 'pipe', 'inherit'] });
} catch (e) {
  console.log(`FAIL voxplore-sim report exited with ${e.status}`);
  process.exit(1);
}
const html = path.join(out, 'report.html');
check(fs.existsSync(html), 'voxplore-sim report wrote report.html');

// 2. The page in the browser.
let browser;
try {
  browser = await chromium.launch({
    executablePath: chromiumPath, headless: true, args: ['--no-sandbox', '--disable-gpu', '--disable-dev-shm-usage'],
  });
} catch (e) {
  console.log(`SKIP: chromium (${chromiumPath}) cannot start here: ${String(e.message).split('\n')[0]}`);
  process.exit(77);
}
const expected = {
  // id: [header cells, body rows, footer rows]
  completeness: [2 + 2 * planners.length, scenes.length, 2],
  'completeness-detail': [13, scenes.length * planners.length, 0],
  reconstruction: [1 + 2 * scenes.length + 4, planners.length, 0],
  runs: [10, runDirs.length, 0],
};

async function checkTablesAndFigures(page, label) {
  for (const [id, [cols, rows, foot]] of Object.entries(expected)) {
    const table = page.locator(`table#${id}`);
    check(await table.isVisible(), `${label}: table #${id} is visible`);
    const box = await table.boundingBox();
    check(box !== null && box.width > 0 && box.height > 0, `${label}: table #${id} has a box (${box && box.width}×${box && box.height})`);
    const heads = await page.$$eval(`table#${id} thead th`, (ths) => ths.map((th) => th.textContent.trim()));
    check(heads.length === cols, `${label}: #${id} has ${cols} header cells (${heads.length})`);
    const body = await page.locator(`table#${id} tbody tr`).count();
    check(body === rows, `${label}: #${id} has ${rows} rows (${body})`);
    const footer = await page.locator(`table#${id} tfoot tr`).count();
    check(footer === foot, `${label}: #${id} has ${foot} summary rows (${footer})`);
  }
  const runHeads = await page.$$eval('table#runs thead th', (ths) => ths.map((th) => th.textContent.trim()));
  check(JSON.stringify(runHeads) === JSON.stringify(['scene', 'method', 'seed', 'end reason', 'coverage (%)', 'F-score',
    'RMSE (cm)', 'sim time (s)', 'collisions', 'files']), `${label}: the run index's header is ${runHeads.join(' | ')}`);
  const svgs = page.locator('figure svg');
  const n = await svgs.count();
  check(n === 3 * scenes.length, `${label}: ${3 * scenes.length} figures inline (${n})`);
  for (let i = 0; i < n; ++i) {
    const box = await svgs.nth(i).boundingBox();
    check(box !== null && box.width > 100 && box.height > 100, `${label}: figure ${i} renders (${box && Math.round(box.width)}×${box && Math.round(box.height)})`);
  }
  for (const kind of ['volume', 'recall']) {
    const figures = page.locator(`figure.${kind} svg`);
    for (let i = 0; i < await figures.count(); ++i) {
      const bands = figures.nth(i).locator('path.band');
      check(await bands.count() === planners.length, `${label}: ${kind} figure ${i} has ${planners.length} bands`);
      const box = await bands.first().boundingBox();
      check(box !== null && box.width > 0 && box.height > 0, `${label}: ${kind} figure ${i}'s band is drawn`);
    }
  }
  const points = await page.locator('figure.t95_fscore svg .pt').count();
  check(points === runDirs.length - unscored.size, `${label}: one scatter point per scored run (${points})`);
}

const requests = [];
const errors = [];
const context = await browser.newContext({ viewport: { width: 1300, height: 900 } });
const page = await context.newPage();
page.on('request', (r) => { if (!r.url().startsWith('file:')) requests.push(r.url()); });
page.on('pageerror', (e) => errors.push(String(e)));
page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
await page.goto(pathToFileURL(html).href);
await checkTablesAndFigures(page, 'with JavaScript');

// 3. Sorting by a clicked header.
const column = async (col) => page.$$eval('table#runs tbody tr', (trs, c) => trs.map((tr) => tr.cells[c].textContent.trim()), col);
const numbers = (cells) => cells.filter((c) => c !== '–').map(Number);
const ascending = (v) => v.every((x, i) => i === 0 || v[i - 1] <= x);
const descending = (v) => v.every((x, i) => i === 0 || v[i - 1] >= x);
const header = (col) => page.locator('table#runs thead th').nth(col).locator('button');
await header(4).click();
let cov = await column(4);
check(ascending(numbers(cov)) && cov.length === runDirs.length, `coverage sorted up: ${cov.join(' ')}`);
check(cov[0] === '80.0' && cov[cov.length - 1] === '99.0', 'numerically, from 80.0 to 99.0');
await header(4).click();
cov = await column(4);
check(descending(numbers(cov)), `a second click reverses it: ${cov.join(' ')}`);
await header(5).click();
let f = await column(5);
check(ascending(numbers(f)) && f.slice(-unscored.size).every((c) => c === '–'), `F-score sorted up, "–" last: ${f.join(' ')}`);
await header(5).click();
f = await column(5);
check(descending(numbers(f)) && f.slice(-unscored.size).every((c) => c === '–'), `and down, "–" still last: ${f.join(' ')}`);
check(await page.locator('table#runs thead th').nth(5).getAttribute('aria-sort') === 'descending', 'the header says how it is sorted');
// A row keeps its cells: the run with the lowest coverage is offices_a classic seed 2.
await header(4).click();
const first = await page.$$eval('table#runs tbody tr:first-child td', (tds) => tds.slice(0, 5).map((td) => td.textContent.trim()));
check(first.join(',') === 'offices_a,classic,2,time budget,80.0', `rows move whole: ${first.join(',')}`);
// The run index's links resolve to the run's files.
const href = await page.locator('table#runs tbody tr:first-child a', { hasText: 'summary.json' }).getAttribute('href');
check(href !== null && fs.existsSync(path.join(out, decodeURIComponent(href))), `the summary.json link resolves (${href})`);

// 5. The screenshot, sorted, as a person sees it.
await page.screenshot({ path: path.join(work, 'report.png'), fullPage: true });
check(fs.statSync(path.join(work, 'report.png')).size > 10000, `screenshot in ${path.join(work, 'report.png')}`);
check(requests.length === 0, `nothing fetched but the page (${requests.join(', ') || 'none'})`);
check(errors.length === 0, `no script error (${errors.join('; ') || 'none'})`);

// 4. Without JavaScript.
const plain = await browser.newContext({ javaScriptEnabled: false, viewport: { width: 1300, height: 900 } });
const plainPage = await plain.newPage();
await plainPage.goto(pathToFileURL(html).href);
await checkTablesAndFigures(plainPage, 'without JavaScript');
check(await plainPage.locator('th button').count() === 0, 'without JavaScript: plain headers, no sort buttons');

await browser.close();
console.log(failures === 0 ? 'report_in_browser: all checks passed' : `report_in_browser: ${failures} check(s) failed`);
process.exit(failures === 0 ? 0 : 1);
