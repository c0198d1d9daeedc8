// The viewer in a real headless browser (Debian chromium, software WebGL through SwiftShader),
// driven by playwright-core. Run by scripts/test on the viewer of a `quick` episode pair:
//   node viewer/test/browser_test.mjs VIEWER_DIR OUT_DIR RUN_DIR...
// Checks: the page reports ready with no console error; the WebGL canvases are not blank; moving to
// planning step k shows the pool size and the chosen key planning.jsonl has for step k; toggling
// the proxies changes the picture; the arrow key moves to the next planning step. Screenshots go
// to OUT_DIR.

import { chromium } from "playwright-core";
import fs from "node:fs";
import path from "node:path";

const [viewerDir, outDir, ...runs] = process.argv.slice(2);
if (!viewerDir || !outDir || runs.length === 0) {
  console.error("usage: browser_test.mjs VIEWER_DIR OUT_DIR RUN_DIR...");
  process.exit(2);
}
fs.mkdirSync(outDir, { recursive: true });
const readLines = (f) => fs.readFileSync(f, "utf8").split("\n").filter((l) => l.trim()).map((l) => JSON.parse(l));

const failures = [];
const check = (ok, what) => { if (!ok) failures.push(what); };

const browser = await chromium.launch({
  executablePath: process.env.OCCAMVIEW_CHROMIUM || "/usr/bin/chromium",
  // SwiftShader for WebGL without a GPU; no network (the machine has none, and the page needs none).
  args: ["--no-sandbox", "--enable-unsafe-swiftshader", "--use-angle=swiftshader", "--ignore-gpu-blocklist",
         "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run"],
});
try {
  const page = await browser.newPage({ viewport: { width: 1400, height: 800 } });
  const errors = [];
  page.on("console", (m) => { if (m.type() === "error") errors.push(m.text()); });
  page.on("pageerror", (e) => errors.push(e.message));
  const t0 = Date.now();
  await page.goto("file://" + path.resolve(viewerDir, "index.html"));
  await page.waitForFunction(() => window.occamview && (window.occamview.ready || window.occamview.error), null, { timeout: 180000 });
  const loadMs = Date.now() - t0;
  const err = await page.evaluate(() => window.occamview.error);
  check(!err, "the page reported an error: " + err);
  await page.waitForTimeout(500);
  await page.screenshot({ path: path.join(outDir, "viewer.png") });

  // Not blank: the luminance variance of every pane's canvas.
  const stats = [];
  for (let i = 0; i < runs.length; ++i) stats.push(await page.evaluate((k) => window.occamview.pixelStats(k), i));
  stats.forEach((s, i) => check(s.variance > 100, `pane ${i} looks blank: luminance variance ${s.variance.toFixed(1)}`));

  // Planning step k of each run: the panel shows planning.jsonl's pool size and chosen key.
  for (let r = 0; r < runs.length; ++r) {
    const plan = readLines(path.join(runs[r], "planning.jsonl"));
    const planned = plan.map((p, k) => [p, k]).filter(([p]) => p.status === "planned" &&
                                                      plan.filter((q) => q.frame === p.frame).length === 1);
    if (!planned.length) { failures.push(`run ${r}: no planned step to check`); continue; }
    const [want, k] = planned[Math.floor(planned.length / 2)];
    await page.evaluate(([run, step]) => window.occamview.gotoStep(run, step), [r, k]);
    const got = await page.evaluate((run) => {
      const s = document.querySelector(`.run[data-run="${run}"] .step`);
      return s ? { ...s.dataset, text: s.textContent } : null;
    }, r);
    check(got && got.step === String(k), `run ${r}: the panel shows step ${got && got.step}, not ${k}`);
    check(got && got.pool === String(want.pool_size) && got.text.includes(String(want.pool_size)),
          `run ${r} step ${k}: pool size ${got && got.pool}, planning.jsonl says ${want.pool_size}`);
    check(got && got.chosen === String(want.chosen.key) && got.text.includes(String(want.chosen.key)),
          `run ${r} step ${k}: chosen key ${got && got.chosen}, planning.jsonl says ${want.chosen.key}`);
    if (r === runs.length - 1) await page.screenshot({ path: path.join(outDir, `run${r}_step${k}.png`) });
  }

  // Proxies: at a step of a run whose selection had proxy voxels, hiding them changes the picture.
  let proxyRun = -1, proxyStep = -1;
  for (let r = 0; r < runs.length && proxyRun < 0; ++r) {
    const f = path.join(runs[r], "planning_scene.jsonl");
    if (!fs.existsSync(f)) continue;
    for (const s of readLines(f)) {
      if (s.proxies.some((p) => p.voxels.length > 50)) { proxyRun = r; proxyStep = s.step; break; }
    }
  }
  check(proxyRun >= 0, "no run has a planning step with proxies (is one of the runs an OccamView run?)");
  if (proxyRun >= 0) {
    await page.evaluate(([run, step]) => window.occamview.gotoStep(run, step), [proxyRun, proxyStep]);
    await page.evaluate(() => window.occamview.toggle("proxies", true));
    const on = await page.evaluate((k) => window.occamview.pixelStats(k), proxyRun);
    await page.screenshot({ path: path.join(outDir, "proxies_on.png") });
    await page.evaluate(() => window.occamview.toggle("proxies", false));
    const off = await page.evaluate((k) => window.occamview.pixelStats(k), proxyRun);
    await page.screenshot({ path: path.join(outDir, "proxies_off.png") });
    check(on.hash !== off.hash, "toggling the proxies did not change the picture");
    await page.evaluate(() => window.occamview.toggle("proxies", true));
  }

  // Keyboard: → moves to a later planning frame.
  await page.evaluate(() => window.occamview.setFrame(0));
  await page.locator("#views").click({ position: { x: 5, y: 5 } });
  await page.keyboard.press("ArrowRight");
  await page.waitForFunction(() => window.occamview.state().frame > 0, null, { timeout: 10000 }).catch(() => {});
  const frame = await page.evaluate(() => window.occamview.state().frame);
  check(frame > 0, "the → key did not move to the next planning step");

  check(errors.length === 0, "console errors: " + errors.join(" | "));
  const size = fs.readdirSync(path.join(viewerDir, "data")).reduce((n, f) => n + fs.statSync(path.join(viewerDir, "data", f)).size, 0) +
               fs.statSync(path.join(viewerDir, "viewer.js")).size;
  if (failures.length === 0) {
    console.log(`browser test: ready in ${(loadMs / 1000).toFixed(1)} s, ${runs.length} panes not blank ` +
                `(variance ${stats.map((s) => s.variance.toFixed(0)).join(", ")}), steps, proxies toggle and keys checked; ` +
                `viewer ${(size / 1e6).toFixed(1)} MB; screenshots in ${outDir}`);
  }
} finally {
  await browser.close();
}
if (failures.length) {
  for (const f of failures) console.error("browser test: " + f);
  process.exit(1);
}
