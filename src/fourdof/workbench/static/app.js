// fourdof workbench page: setup fields -> POST /api/evaluate -> tables and plots.
// Every text from the server is put in the page as text (textContent), never as HTML.
"use strict";

const state = {
  setup: null,        // GET /api/setup
  keys: {},           // dotted key -> key description
  seq: 0,             // number of the latest request sent
  busy: false,
  pending: false,
  timer: null,
  last: null,         // the last good evaluation
};

const AXLE_TITLE = { front: "Front axle", rear: "Rear axle", car: "Whole car" };

function el(tag, attrs = {}, text = null) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === "class") e.className = v; else e.setAttribute(k, v);
  }
  if (text !== null) e.textContent = text;
  return e;
}

function fmt(v, digits) {
  if (v === null || v === undefined || Number.isNaN(v)) return "—";
  return Number(v).toFixed(digits);
}

function signed(v, digits) {
  if (v === null || v === undefined || Number.isNaN(v)) return "—";
  const s = Number(v).toFixed(digits);
  return (Number(s) >= 0 && !s.startsWith("-") ? "+" : "") + s;
}

// ---------------------------------------------------------------- setup fields
function buildFields() {
  const root = document.getElementById("fields");
  root.textContent = "";
  let axleDiv = null, axle = null;
  for (const g of state.setup.groups) {
    if (g.axle !== axle) {
      axle = g.axle;
      axleDiv = el("div", { class: "axle", "data-axle": axle });
      axleDiv.appendChild(el("h3", {}, AXLE_TITLE[axle] || axle));
      root.appendChild(axleDiv);
    }
    const fs = el("fieldset", { "data-block": g.block });
    fs.appendChild(el("legend", {}, g.block));
    for (const k of g.keys) {
      state.keys[k.key] = k;
      fs.appendChild(buildField(k));
    }
    axleDiv.appendChild(fs);
  }
}

function addKey() {
  const input = document.getElementById("add-key");
  const key = input.value.trim();
  if (!key || state.keys[key]) { input.focus(); return; }
  const unit = "";  // the server knows units by name; an added key shows none until it is set
  const k = { key, text: "", kind: "added", unit, base: null, min: null, max: null };
  state.keys[key] = k;
  const row = buildField(k);
  row.classList.add("added");
  row.querySelector(".base").textContent = "not in the file";
  const drop = el("button", { type: "button", "aria-label": "remove " + key }, "remove");
  drop.addEventListener("click", () => { delete state.keys[key]; row.remove(); schedule(0); });
  row.insertBefore(drop, row.querySelector(".error"));
  document.getElementById("added").appendChild(row);
  input.value = "";
  row.querySelector("input[type=text]").focus();
}

function buildField(k) {
  const row = el("div", { class: "field", "data-key": k.key });
  const short = k.kind === "added" ? k.key : (k.key.split(".").slice(1).join(".") || k.key);
  const label = el("label", { class: "key", for: "f-" + k.key, title: k.key }, short);
  const input = el("input", { type: "text", id: "f-" + k.key, "data-testid": "field-" + k.key,
                              value: k.text, spellcheck: "false" });
  const base = el("span", { class: "base" }, "base " + k.text + (k.kind === "number" && k.unit ? " " + k.unit : ""));
  row.append(label, input, base);
  if (k.kind === "number" && k.min !== null && k.max !== null && k.max > k.min) {
    const slider = el("input", { type: "range", min: k.min, max: k.max, step: k.step,
                                 value: k.base, "aria-label": k.key + " slider" });
    slider.addEventListener("input", () => { input.value = slider.value; onEdit(k.key, false); });
    row.appendChild(slider);
    input.addEventListener("input", () => {
      const v = Number(input.value);
      if (Number.isFinite(v)) slider.value = v;
    });
  }
  const err = el("div", { class: "error", "data-testid": "error-" + k.key });
  row.appendChild(err);
  input.addEventListener("input", () => onEdit(k.key, false));
  input.addEventListener("change", () => onEdit(k.key, true));
  return row;
}

function edits() {
  const out = {};
  for (const [key, k] of Object.entries(state.keys)) {
    const v = document.getElementById("f-" + key).value;
    if (v.trim() !== k.text) out[key] = v.trim();
  }
  return out;
}

function onEdit(key, now) {
  const row = document.querySelector(`.field[data-key="${CSS.escape(key)}"]`);
  if (row) row.classList.toggle("edited", row.querySelector("input[type=text]").value.trim() !== state.keys[key].text);
  schedule(now ? 0 : 350);
}

function schedule(ms) {
  clearTimeout(state.timer);
  state.timer = setTimeout(evaluate, ms);
}

function testSpec() {
  return {
    mode: document.getElementById("test-mode").value,
    value: Number(document.getElementById("test-value").value),
    ay_g: Number(document.getElementById("test-ay").value),
  };
}

async function post(url, body) {
  const r = await fetch(url, { method: "POST", headers: { "Content-Type": "application/json" },
                               body: JSON.stringify(body) });
  return r.json();
}

// ---------------------------------------------------------------- evaluation
async function evaluate() {
  if (state.busy) { state.pending = true; return; }
  state.busy = true;
  const seq = ++state.seq;
  const t0 = performance.now();
  setStatus("computing…", "computing");
  let res;
  try {
    res = await post("/api/evaluate", { fields: edits(), test: testSpec() });
  } catch (e) {
    res = { ok: false, errors: {}, message: "no answer from the server: " + e };
  }
  state.busy = false;
  if (state.pending) { state.pending = false; schedule(0); }
  if (seq !== state.seq) return;
  showErrors(res);
  if (res.ok) {
    state.last = res;
    showResults(res);
    const dt = (performance.now() - t0) / 1000;
    const n = Object.keys(res.overrides).length;
    setStatus(`updated in ${dt.toFixed(2)} s (server ${res.compute_s.toFixed(2)} s${res.cached ? ", cached" : ""}); `
              + `${n} edited key(s)` + (n ? ": " + Object.entries(res.overrides).map(([k, v]) => `${k}=${v}`).join(", ") : ""), "done");
  } else if (res.failed) {
    showFailure(res);
    setStatus("the edited car did not converge at the reference point (see above)", "failed");
  } else {
    setStatus("not applied: " + (res.message || "a value was refused (see the field)")
              + " — the results shown are the last good ones", "refused");
  }
}

function setStatus(text, kind) {
  const s = document.getElementById("status");
  s.textContent = text;
  s.dataset.state = kind;
}

function showErrors(res) {
  for (const e of document.querySelectorAll(".field .error")) e.textContent = "";
  for (const [key, msg] of Object.entries(res.errors || {})) {
    const e = document.querySelector(`[data-testid="error-${CSS.escape(key)}"]`);
    if (e) e.textContent = msg;
  }
  const g = document.getElementById("general-error");
  const general = !res.ok && !res.failed && !res.test_error && res.message;
  g.hidden = !general;
  g.textContent = general || "";
  document.getElementById("test-error").textContent = res.test_error ? res.message : "";
}

function showFailure(res) {
  const f = document.getElementById("failure");
  f.hidden = false;
  f.textContent = "Edited car NOT CONVERGED — " + res.failed.cause + ": " + res.failed.detail
                  + ". Nothing of the edited car is plotted for this setup.";
  document.getElementById("verdict").textContent =
    "No verdict for this setup: the edited car did not converge at the reference point.";
  // the edited car's numbers of an earlier setup are not shown as if they were this one's
  for (const tr of document.querySelectorAll("#metrics tr[data-metric]")) {
    tr.children[2].textContent = "—";
    tr.children[3].textContent = "—";
  }
  for (const id of ["metrics", "corners", "balance", "axles"]) {
    const t = document.getElementById(id);
    t.classList.add("stale");
    t.title = "last converged setup, not this one";
  }
  const conv = document.getElementById("convergence");
  conv.textContent = "";
  conv.appendChild(el("p", { "data-testid": "conv-point" },
    `Reference point: NOT converged — ${res.failed.cause}: ${res.failed.detail}`));
  if (state.last) drawPlots(state.last, false);
}

const METRICS = [
  // label, key in metrics (or a function), digits, scale
  ["front share of lateral LT [%]", "lateral_load_transfer_front_share", 2, 100],
  ["steer [deg] (road wheel)", "steer_deg", 3, 1],
  ["understeer angle δ − L/R [deg]", "understeer_angle_deg", 4, 1],
  ["body slip [deg]", "body_slip_deg", 3, 1],
  ["roll front [deg]", "roll_front_deg", 3, 1],
  ["roll rear [deg]", "roll_rear_deg", 3, 1],
  ["load FL [N]", "FL_normal_load_N", 0, 1],
  ["load FR [N]", "FR_normal_load_N", 0, 1],
  ["load RL [N]", "RL_normal_load_N", 0, 1],
  ["load RR [N]", "RR_normal_load_N", 0, 1],
];

function row(table, cells, attrs = {}) {
  const tr = el("tr", attrs);
  cells.forEach((c, i) => tr.appendChild(el(i === 0 ? "th" : "td", {}, c)));
  table.appendChild(tr);
  return tr;
}

function showResults(res) {
  document.getElementById("failure").hidden = true;
  for (const id of ["metrics", "corners", "balance", "axles"]) {
    document.getElementById(id).classList.remove("stale");
    document.getElementById(id).removeAttribute("title");
  }
  document.getElementById("verdict").textContent = res.verdict;
  document.getElementById("reference").textContent =
    `${res.test}; reference point ${res.reference_ay_g.toFixed(3)} g` + (res.reference_note ? ` (${res.reference_note})` : "");
  const m = res.metrics;
  const t = document.getElementById("metrics");
  t.textContent = "";
  row(t, ["", "base", "edited", "change"]);
  for (const [label, key, d, s] of METRICS) {
    const b = m.base[key] * s, c = m.changed[key] * s;
    const tr = row(t, [label, fmt(b, d), fmt(c, d), signed(c - b, d)], { "data-metric": key });
    tr.lastChild.dataset.testid = "change-" + key;
  }
  for (const a of ["front", "rear"]) {
    for (const part of ["geometric", "elastic", "unsprung", "total"]) {
      const key = `${a}_${part}_load_transfer_N`;
      const b = m.base[key], c = m.changed[key];
      row(t, [`${a} ${part} load transfer [N]`, fmt(b, 1), fmt(c, 1), signed(c - b, 1)], { "data-metric": key });
    }
  }
  const gb = res.gradients.base, gc = res.gradients.changed;
  const grad = [["understeer gradient [deg/g]", "understeer_deg_per_g", 4],
                ["roll gradient front [deg/g]", "roll_front_deg_per_g", 3],
                ["roll gradient rear [deg/g]", "roll_rear_deg_per_g", 3],
                ["body-slip gradient [deg/g]", "body_slip_deg_per_g", 3],
                ["characteristic speed [m/s]", "characteristic_speed_m_s", 1],
                ["critical speed [m/s]", "critical_speed_m_s", 1]];
  for (const [label, key, d] of grad) {
    const b = gb[key], c = gc[key];
    const ch = (b === null || c === null) ? "—" : signed(c - b, d);
    row(t, [label, fmt(b, d), fmt(c, d), ch], { "data-metric": key });
  }
  const lb = res.limit.base, lc = res.limit.changed;
  row(t, ["limit lateral acceleration [g]", fmt(lb.lateral_acceleration_g, 4), fmt(lc.lateral_acceleration_g, 4),
          signed(lc.lateral_acceleration_g - lb.lateral_acceleration_g, 4)], { "data-metric": "limit" });
  const cause = row(t, ["limit cause", lb.cause, lc.cause, ""], { "data-metric": "limit_cause" });
  cause.title = "edited: " + (lc.detail || "");
  drawPlots(res, true);
  forcePath(res.edited_point, res.base_point);
  convergence(res);
}

// ---------------------------------------------------------------- force path
function forcePath(p, b) {
  const corners = ["FL", "FR", "RL", "RR"];
  const t = document.getElementById("corners");
  t.textContent = "";
  row(t, ["", ...corners]);
  const items = [["normal load Fz [N]", "normal_load_N", 0], ["load change ΔFz [N]", "load_change_N", 0],
                 ["(base) normal load [N]", null, 0],
                 ["slip angle [deg]", "slip_angle_deg", 3], ["inclination (tyre) [deg]", "inclination_deg", 3],
                 ["camber (road) [deg]", "camber_deg", 3], ["wheel steer [deg]", "steer_deg", 3],
                 ["Fy (tyre frame) [N]", "lateral_force_N", 0], ["Fy (vehicle frame) [N]", "lateral_force_vehicle_N", 0],
                 ["aligning moment [N m]", "aligning_moment_N_m", 1],
                 ["wheel travel [mm]", "wheel_travel_m", 1, 1000], ["installation ratio", "installation_ratio", 3],
                 ["spring force change [N]", "spring_force_change_N", 0], ["bar force [N]", "bar_force_N", 0],
                 ["jacking force [N]", "jacking_force_N", 0], ["bump stop force [N]", "bump_stop_force_N", 0]];
  for (const [label, key, d, s = 1] of items) {
    if (key === null) {
      row(t, [label, ...corners.map(c => fmt(b.corners[c].normal_load_N, d))]);
    } else {
      row(t, [label, ...corners.map(c => fmt(p.corners[c][key] * s, d))]);
    }
  }
  const bal = document.getElementById("balance");
  bal.textContent = "";
  const B = p.balance;
  row(bal, ["", "edited", "base"]);
  row(bal, ["ΣFy of the tyres [N]", fmt(B.sum_lateral_force_N, 1), fmt(b.balance.sum_lateral_force_N, 1)]);
  row(bal, ["m·a·cos β needed [N]", fmt(B.required_lateral_force_N, 1), fmt(b.balance.required_lateral_force_N, 1)]);
  row(bal, ["front axle Fy [N]", fmt(p.axles.front.lateral_force_N, 1), fmt(b.axles.front.lateral_force_N, 1)]);
  row(bal, ["rear axle Fy [N]", fmt(p.axles.rear.lateral_force_N, 1), fmt(b.axles.rear.lateral_force_N, 1)]);
  row(bal, ["ΣMz about the CG [N m]", B.sum_yaw_moment_N_m.toExponential(2), b.balance.sum_yaw_moment_N_m.toExponential(2)]);
  row(bal, ["ΣFz [N]", fmt(B.sum_normal_load_N, 1), fmt(b.balance.sum_normal_load_N, 1)]);
  row(bal, ["weight + downforce [N]", fmt(B.weight_plus_downforce_N, 1), fmt(b.balance.weight_plus_downforce_N, 1)]);
  row(bal, ["steer [deg]", fmt(p.body.steer_deg, 3), fmt(b.body.steer_deg, 3)]);
  row(bal, ["body slip [deg]", fmt(p.body.body_slip_deg, 3), fmt(b.body.body_slip_deg, 3)]);
  row(bal, ["speed [m/s]", fmt(p.operating_point.speed_m_s, 2), fmt(b.operating_point.speed_m_s, 2)]);
  const ax = document.getElementById("axles");
  ax.textContent = "";
  row(ax, ["", "front", "rear", "front (base)", "rear (base)"]);
  for (const part of ["geometric", "elastic", "unsprung", "total"]) {
    row(ax, [`${part} load transfer [N]`, fmt(p.axles.front.load_transfer_N[part], 1), fmt(p.axles.rear.load_transfer_N[part], 1),
             fmt(b.axles.front.load_transfer_N[part], 1), fmt(b.axles.rear.load_transfer_N[part], 1)]);
  }
  for (const [label, key, d] of [["roll stiffness [N m/deg]", "roll_stiffness_N_m_per_deg", 1],
                                 ["  of which springs", "spring_roll_stiffness_N_m_per_deg", 1],
                                 ["  of which bar", "bar_roll_stiffness_N_m_per_deg", 1],
                                 ["roll-centre height [mm]", "roll_centre_height_m", 1, 1000]]) {
    const s = key === "roll_centre_height_m" ? 1000 : 1;
    row(ax, [label, fmt(p.axles.front[key] * s, d), fmt(p.axles.rear[key] * s, d),
             fmt(b.axles.front[key] * s, d), fmt(b.axles.rear[key] * s, d)]);
  }
  row(ax, ["front share of lateral LT [%]", fmt(100 * p.balance.lateral_load_transfer_front_share, 2), "",
           fmt(100 * b.balance.lateral_load_transfer_front_share, 2), ""]);
}

function convergence(res) {
  const c = res.edited_point.convergence, s = res.edited_curve.convergence, lim = res.edited_curve.limit;
  const div = document.getElementById("convergence");
  div.textContent = "";
  div.appendChild(el("p", { "data-testid": "conv-point" },
    `Reference point: ${c.converged ? "converged" : "NOT converged"} by ${c.method} in ${c.iterations} iterations; `
    + `largest scaled residual ${Number(c.max_scaled_residual).toExponential(2)} (tolerance ${Number(c.tolerance).toExponential(0)}).`));
  const t = el("table", { class: "num" });
  row(t, ["residual family", "residual"]);
  for (const [k, v] of Object.entries(c.residuals)) row(t, [k, Number(v).toExponential(2)]);
  div.appendChild(t);
  div.appendChild(el("p", { "data-testid": "conv-sweep" },
    `Sweep: ${s.points} points plotted, every one converged (${s.solves} solves; at most ${s.max_iterations} `
    + `iterations; largest scaled residual ${Number(s.worst_scaled_residual).toExponential(2)}). `
    + `It ends at the limit ${fmt(lim.lateral_acceleration_g, 4)} g: ${lim.cause} — ${lim.detail}`));
  const ev = res.edited_curve.events;
  if (ev.length) {
    div.appendChild(el("p", {}, "Events: " + ev.map(e => `${e.event} from ${fmt(e.lateral_acceleration_g, 3)} g`).join("; ")));
  }
}

// ---------------------------------------------------------------- plots
function lines(res, withEdited, ykey, name, dash = "solid") {
  const out = [{ x: res.base_curve.ay_g, y: res.base_curve[ykey], name: "base " + name, mode: "lines",
                 line: { color: "#1f77b4", dash } }];
  if (withEdited) {
    out.push({ x: res.edited_curve.ay_g, y: res.edited_curve[ykey], name: "edited " + name, mode: "lines",
               line: { color: "#d62728", dash } });
  }
  return out;
}

function limitMarks(res, withEdited) {
  const out = [];
  const curves = withEdited ? [["base", res.base_curve, "#1f77b4"], ["edited", res.edited_curve, "#d62728"]]
                            : [["base", res.base_curve, "#1f77b4"]];
  for (const [name, c, color] of curves) {
    out.push({ type: "line", x0: c.limit.lateral_acceleration_g, x1: c.limit.lateral_acceleration_g,
               yref: "paper", y0: 0, y1: 1, line: { color, width: 1, dash: "dot" } });
  }
  return out;
}

function plot(id, traces, title, ytitle, res, withEdited) {
  if (typeof Plotly === "undefined") return;
  Plotly.react(id, traces, {
    title: { text: title, font: { size: 13 } }, margin: { l: 55, r: 10, t: 30, b: 40 },
    xaxis: { title: { text: "a_y [g]" } }, yaxis: { title: { text: ytitle } },
    showlegend: true, legend: { font: { size: 10 } }, shapes: limitMarks(res, withEdited),
  }, { displayModeBar: false, responsive: true });
}

function drawPlots(res, withEdited) {
  const e = withEdited;
  plot("plot-steer", lines(res, e, "steer_deg", "steer"), "Steer vs a_y (dotted: limit)", "road-wheel steer [deg]", res, e);
  plot("plot-understeer", lines(res, e, "understeer_angle_deg", "δ − L/R"), "Understeer angle vs a_y", "δ − L/R [deg]", res, e);
  plot("plot-roll", [...lines(res, e, "roll_front_deg", "front"), ...lines(res, e, "roll_rear_deg", "rear", "dash")],
       "Roll per axle", "roll [deg]", res, e);
  const loads = [];
  for (const [c, dash] of [["FL", "solid"], ["FR", "dash"], ["RL", "dot"], ["RR", "dashdot"]]) {
    loads.push(...lines(res, e, `load_${c}_N`, c, dash));
  }
  plot("plot-loads", loads, "Wheel loads", "Fz [N]", res, e);
  const lt = [];
  for (const [part, dash] of [["geometric", "dot"], ["elastic", "solid"], ["unsprung", "dash"]]) {
    lt.push(...lines(res, e, `front_${part}_N`, `front ${part}`, dash));
  }
  plot("plot-lt", lt, "Front load-transfer split", "ΔFz [N]", res, e);
  const sh = lines(res, e, "front_share", "front share");
  plot("plot-share", sh, "Front share of lateral load transfer", "share [-]", res, e);
  splitBars(res, e);
}

function splitBars(res, withEdited) {
  // the load-transfer split per axle at the reference point, base and edited side by side
  if (typeof Plotly === "undefined") return;
  const parts = ["geometric", "elastic", "unsprung"];
  const x = [], names = [];
  for (const a of ["front", "rear"]) for (const p of parts) { names.push(`${a}_${p}_load_transfer_N`); x.push(`${a} ${p}`); }
  const traces = [{ type: "bar", name: "base", x, y: names.map(k => res.metrics.base[k]), marker: { color: "#1f77b4" } }];
  if (withEdited) {
    traces.push({ type: "bar", name: "edited", x, y: names.map(k => res.metrics.changed[k]), marker: { color: "#d62728" } });
  }
  Plotly.react("plot-split", traces, {
    title: { text: `Load-transfer split per axle at ${res.reference_ay_g.toFixed(2)} g`, font: { size: 13 } },
    margin: { l: 55, r: 10, t: 30, b: 60 }, barmode: "group", yaxis: { title: { text: "ΔFz [N]" } },
    legend: { font: { size: 10 } },
  }, { displayModeBar: false, responsive: true });
}

// ---------------------------------------------------------------- save
async function save(overwrite) {
  const st = document.getElementById("save-status");
  const name = document.getElementById("save-name").value.trim();
  st.textContent = "saving…";
  const res = await post("/api/save", { name, fields: edits(), overwrite });
  showErrors({ ok: res.ok, errors: res.errors || {} });
  if (res.ok && res.base_replaced) {
    // the base file now holds the edits: start again from it
    window.location.reload();
  } else if (res.ok) {
    st.textContent = `saved ${res.name} (${res.edits} edited key(s)) beside the base file`;
    st.dataset.state = "saved";
  } else if (res.exists && !overwrite) {
    if (window.confirm(res.message + "\n\nOverwrite it?")) return save(true);
    st.textContent = "not saved: " + res.message;
    st.dataset.state = "refused";
  } else {
    st.textContent = "not saved: " + (res.message || "a value was refused (see the field)");
    st.dataset.state = "refused";
  }
}

// ---------------------------------------------------------------- start
async function start() {
  const r = await fetch("/api/setup");
  state.setup = await r.json();
  document.getElementById("car-name").textContent = state.setup.name;
  document.getElementById("car-file").textContent = state.setup.file;
  const stem = state.setup.file.replace(/\.toml$/, "");
  document.getElementById("save-name").value = stem + "_edited.toml";
  const sel = document.getElementById("test-mode");
  for (const [mode, label] of Object.entries(state.setup.tests)) {
    const o = el("option", { value: mode }, mode.replace("_", " "));
    o.dataset.label = label;
    sel.appendChild(o);
  }
  const d = state.setup.default_test;
  sel.value = d.mode;
  document.getElementById("test-value").value = d.value;
  document.getElementById("test-ay").value = d.ay_g;
  sel.addEventListener("change", () => {
    const label = sel.selectedOptions[0].dataset.label;
    document.getElementById("test-value-label").textContent = label;
    document.getElementById("test-value").value = sel.value === "constant_speed" ? 25 : 50;
    schedule(0);
  });
  for (const id of ["test-value", "test-ay"]) {
    document.getElementById(id).addEventListener("change", () => schedule(0));
  }
  document.getElementById("test-form").addEventListener("submit", ev => { ev.preventDefault(); schedule(0); });
  document.getElementById("save-button").addEventListener("click", () => save(false));
  document.getElementById("add-button").addEventListener("click", addKey);
  document.getElementById("add-key").addEventListener("keydown", ev => { if (ev.key === "Enter") addKey(); });
  buildFields();
  schedule(0);
}

document.addEventListener("DOMContentLoaded", start);
