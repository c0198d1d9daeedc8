// The page around the 3D panes: toolbar, timeline with planning-step ticks, side panel, metric plot.

import { budgetAt, igColor, stepAt } from "./util.js";

const css = `
body { margin: 0; font: 13px/1.35 system-ui, sans-serif; background: #15171a; color: #ddd; }
#root { display: grid; grid-template-columns: 1fr 340px; grid-template-rows: auto 1fr auto; height: 100vh; }
#bar { grid-column: 1 / 3; display: flex; flex-wrap: wrap; gap: 10px; align-items: center; padding: 6px 10px; background: #1e2024; }
#bar label { white-space: nowrap; }
#views { position: relative; display: flex; min-height: 0; overflow: hidden; touch-action: none; }
.pane-canvas { flex: 1; min-width: 0; height: 100%; border-right: 2px solid #15171a; }
.pane-title { position: absolute; top: 6px; padding: 2px 6px; background: rgba(0,0,0,.55); border-radius: 3px; pointer-events: none; }
#side { grid-row: 2 / 4; grid-column: 2; overflow-y: auto; padding: 8px 10px; background: #1b1d21; border-left: 1px solid #333; }
#side h3 { margin: 10px 0 4px; font-size: 13px; }
#side table { border-collapse: collapse; width: 100%; font-variant-numeric: tabular-nums; }
#side td, #side th { padding: 1px 4px; text-align: right; border-bottom: 1px solid #2a2d32; }
#side td:first-child, #side th:first-child { text-align: left; }
.chosen { color: #ff8c1a; } .geometric { color: #3f8cff; }
#timeline { grid-column: 1; padding: 6px 10px 10px; background: #1e2024; }
#slider { width: 100%; margin: 0; }
#ticks { position: relative; height: 10px; }
#ticks div { position: absolute; width: 2px; height: 10px; }
#plot { width: 100%; height: 120px; }
button { background: #2b2e34; color: #ddd; border: 1px solid #444; border-radius: 3px; padding: 2px 8px; cursor: pointer; }
#status { margin-left: auto; color: #9a9; }
#legend span { margin-right: 8px; white-space: nowrap; }
`;

// Run colours stay clear of the choice markers (orange: chosen, blue: geometric choice).
export const runColors = ["#4cc38a", "#e070c8", "#e6d35a", "#5ad1e6"];

function el(tag, attrs = {}, text) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}

export function buildDom(app, data, layers) {
  const style = el("style");
  style.textContent = css;
  document.head.appendChild(style);
  const root = el("div", { id: "root" });
  const bar = el("div", { id: "bar" });
  const prev = el("button", { id: "prev-step", title: "previous planning step (←)" }, "« step");
  const play = el("button", { id: "play", title: "play (space)" }, "▶");
  const next = el("button", { id: "next-step", title: "next planning step (→)" }, "step »");
  const frameLabel = el("span", { id: "frame-label" });
  bar.append(prev, play, next, frameLabel);
  const keyOf = { splats: "s", mesh: "m", trajectory: "t", candidates: "k", boxes: "b", proxies: "p", coverage: "c" };
  for (const name of Object.keys(layers)) {
    const l = el("label", { title: `toggle (${keyOf[name]})` });
    const box = el("input", { type: "checkbox", id: "toggle-" + name });
    box.checked = layers[name];
    l.append(box, ` ${name} (${keyOf[name]})`);
    bar.append(l);
  }
  const fl = el("label", { title: "the camera at the agent's pose (f)" });
  const follow = el("input", { type: "checkbox", id: "follow" });
  fl.append(follow, " follow the agent (f)");
  bar.append(fl, el("span", { id: "status" }, "loading…"));
  const views = el("div", { id: "views" });
  data.runs.forEach((r, i) => {
    const t = el("div", { class: "pane-title" }, `${r.scene} · ${r.method} · seed ${r.seed}`);
    t.style.left = `calc(${(100 * i) / data.runs.length}% + 6px)`;
    t.style.color = runColors[i % runColors.length];
    views.append(t);
  });
  const side = el("div", { id: "side" });
  const timeline = el("div", { id: "timeline" });
  const slider = el("input", { type: "range", id: "slider", min: "0", max: "0", value: "0", step: "1" });
  const ticks = el("div", { id: "ticks" });
  timeline.append(slider, ticks);
  root.append(bar, views, side, timeline);
  app.append(root);
  return { root, views, side, slider, ticks, prev, next, play, follow, frameLabel };
}

export function renderTicks(dom, data, frames) {
  dom.ticks.replaceChildren();
  data.runs.forEach((r, i) => {
    for (const s of r.steps) {
      const t = el("div", { title: `${r.method}: planning step ${s.index} at frame ${s.frame} (${s.status})` });
      t.style.left = `${(100 * s.frame) / Math.max(1, frames - 1)}%`;
      t.style.top = `${i * 5}px`;
      t.style.height = "5px";
      t.style.background = runColors[i % runColors.length];
      dom.ticks.append(t);
    }
  });
}

const fmt = (v, d = 3) => (v === null || v === undefined ? "–" : typeof v === "number" ? (Number.isInteger(v) ? String(v) : v.toFixed(d)) : String(v));

export function renderPanel(dom, data, panes, state) {
  dom.frameLabel.textContent = `frame ${state.frame}`;
  dom.side.replaceChildren();
  panes.forEach((p, i) => {
    const r = p.run;
    const sec = el("div", { class: "run", "data-run": String(i) });
    const h = el("h3", {}, `${r.method} · ${r.scene} · seed ${r.seed}`);
    h.style.color = runColors[i % runColors.length];
    sec.append(h);
    const b = budgetAt(r.budgets, state.frame);
    if (b) {
      const shown = b.budget <= state.frame + 1 ? `map at f${b.budget}` : `map at f${b.budget} (the first snapshot)`;
      sec.append(el("div", { class: "budget" }, `${shown}: C.R. ${fmt(b.completion_ratio_pct, 2)} %, Comp. ${fmt(b.completion_cm, 2)} cm, ` +
                                                `Acc. ${fmt(b.accuracy_cm, 2)} cm, object C.R. ${fmt(b.object_completion_ratio_pct, 2)} %, ${fmt(b.splats)} Gaussians`));
    }
    const s = stepAt(r.steps, state.frame);
    const info = el("div", { class: "step" });
    if (!s) {
      info.textContent = "before the first planning step";
    } else {
      info.dataset.step = String(s.index);
      info.dataset.pool = String(s.pool_size);
      info.dataset.chosen = s.chosen_key === undefined ? "" : String(s.chosen_key);
      info.dataset.floor = s.floor_size === undefined || s.floor_size === null ? "" : String(s.floor_size);
      const rows = [
        ["planning step", `${s.index + 1} of ${r.steps.length} (frame ${s.frame})`],
        ["status", s.status],
        ["pool size", s.pool_size],
        ["|C_floor|", s.floor_size],
        ["reason", s.reason],
        ["S of the chosen view", s.selection ? s.selection.s : null],
        ["AC of the chosen view", s.selection ? s.selection.ac : null],
        ["fallback", s.fallback || "none"],
        ["changed the geometric choice", s.changed_choice ? "yes" : "no"],
        ["chosen key", s.chosen_key],
        ["geometric choice key", s.geometric_key],
        ["objects in memory", s.objects],
        ["path frames", s.path_frames],
      ];
      const t = el("table");
      for (const [k, v] of rows) {
        const tr = el("tr");
        tr.append(el("td", {}, k), el("td", {}, fmt(v)));
        t.append(tr);
      }
      info.append(t);
      if (s.candidates) {
        info.append(el("h3", {}, "top candidates (IG_geo; AC where computed)"));
        const order = s.candidates.map((c, k) => k).sort((a, b2) => s.candidates[b2].ig_geo - s.candidates[a].ig_geo);
        const floor = new Set(s.floor || []);
        const ct = el("table");
        const hr = el("tr");
        for (const c of ["key", "IG_geo", "AC", "floor"]) hr.append(el("th", {}, c));
        ct.append(hr);
        const lo = Math.min(...s.candidates.map((c) => c.ig_geo)), hi = Math.max(...s.candidates.map((c) => c.ig_geo));
        for (const k of order.slice(0, 8)) {
          const c = s.candidates[k];
          const tr = el("tr", { class: k === s.chosen ? "chosen" : k === s.geometric ? "geometric" : "" });
          const sw = el("td", {}, String(c.key));
          const rgb = igColor(hi > lo ? (c.ig_geo - lo) / (hi - lo) : 1).map((v) => Math.round(255 * v));
          sw.style.borderLeft = `6px solid rgb(${rgb.join(",")})`;
          tr.append(sw, el("td", {}, fmt(c.ig_geo, 4)), el("td", {}, fmt(c.ac, 1)), el("td", {}, floor.has(k) ? "✓" : ""));
          ct.append(tr);
        }
        info.append(ct);
        info.append(el("div", { id: "legend" }, ""));
        info.lastChild.innerHTML = '<span class="chosen">● chosen</span><span class="geometric">● geometric choice</span>' +
                                   "<span>○ floor set</span><span>frusta: IG_geo low → high (violet → yellow)</span>";
      }
    }
    sec.append(info);
    dom.side.append(sec);
  });
  if (!dom.plotBox) {
    dom.plotBox = el("div");
    dom.plotBox.append(el("h3", {}, "Completion Ratio per budget (%)"));
  }
  dom.side.append(dom.plotBox);
  for (const w of data.warnings || []) dom.side.append(el("div", { class: "warning" }, "⚠ " + w));
}

export function renderPlot(dom, data, state) {
  const W = 320, H = 120, m = { l: 30, r: 8, t: 8, b: 18 };
  const all = data.runs.flatMap((r) => r.budgets.filter((b) => b.completion_ratio_pct !== null));
  if (!all.length) return;
  const bmax = Math.max(...all.map((b) => b.budget));
  const ymin = Math.min(...all.map((b) => b.completion_ratio_pct)), ymax = Math.max(...all.map((b) => b.completion_ratio_pct));
  const x = (b) => m.l + ((W - m.l - m.r) * b) / bmax;
  const y = (v) => H - m.b - ((H - m.t - m.b) * (v - ymin)) / Math.max(1e-9, ymax - ymin);
  let svg = `<svg id="plot" viewBox="0 0 ${W} ${H}" xmlns="http://www.w3.org/2000/svg">`;
  svg += `<line x1="${m.l}" y1="${H - m.b}" x2="${W - m.r}" y2="${H - m.b}" stroke="#666"/>`;
  svg += `<text x="2" y="${y(ymax) + 4}" fill="#aaa" font-size="9">${ymax.toFixed(1)}</text><text x="2" y="${y(ymin)}" fill="#aaa" font-size="9">${ymin.toFixed(1)}</text>`;
  data.runs.forEach((r, i) => {
    const pts = r.budgets.filter((b) => b.completion_ratio_pct !== null).map((b) => `${x(b.budget)},${y(b.completion_ratio_pct)}`);
    svg += `<polyline fill="none" stroke="${runColors[i % runColors.length]}" stroke-width="1.5" points="${pts.join(" ")}"/>`;
    for (const b of r.budgets) svg += `<text x="${x(b.budget) - 8}" y="${H - 4}" fill="#aaa" font-size="9">f${b.budget}</text>`;
  });
  svg += `<line x1="${x(state.frame + 1)}" y1="${m.t}" x2="${x(state.frame + 1)}" y2="${H - m.b}" stroke="#fff" stroke-dasharray="2,2"/></svg>`;
  const old = dom.plotBox.querySelector("svg");
  if (old) old.remove();
  dom.plotBox.insertAdjacentHTML("beforeend", svg);
}
