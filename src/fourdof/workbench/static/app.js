// fourdof workbench page: variants of setup edits -> POST /api/evaluate (one per variant,
// each against the chosen baseline) -> headline, table, derived figures and plots.
// Every text from the server is put in the page as text (textContent), never as HTML.
// The plotting bundle loads async: the fields and the tables never wait for it.
"use strict";

const COLORS = ["#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2"];
const BASE_COLOR = "#1f77b4";
const CORNER_COLORS = { FL: "#1f77b4", FR: "#ff7f0e", RL: "#2ca02c", RR: "#d62728" };
const CORNERS = ["FL", "FR", "RL", "RR"];
const AXLE_TITLE = { front: "Front axle", rear: "Rear axle", car: "Whole car" };
const UNIT_STORE = "fourdof.workbench.units";

const state = {
  setup: null, keys: {}, order: [],
  unitChoice: {},           // quantity -> unit shown (remembered in localStorage)
  variants: [{ name: "A", edits: {} }],  // edits: key -> {text, wire, si}
  active: 0,
  baseline: "",             // "" base file | "variant:NAME" | "file:NAME"
  results: {},              // variant name -> last good answer {res, sig}
  pendingSig: {},           // variant name -> signature of the request in flight or done
  queue: [], busy: false, timer: null,
  undo: [], redo: [], snap: null,
  history: [],
  firstResultsMs: null,
};

// what the page asks first: the setup, and the audit of the base file on the default test;
// the server puts both in the page when it has them (a JSON block), else they are asked for
// as soon as this script runs
const EARLY_TEST = { mode: "constant_radius", value: 50, ay_g: 1 };
const EARLY_BODY = JSON.stringify({ fields: {}, test: EARLY_TEST, baseline: null });
const EMBEDDED = (() => {
  try { return JSON.parse(document.getElementById("early-data").textContent) || {}; } catch (e) { return {}; }
})();
const EARLY = {
  setup: EMBEDDED.setup ? Promise.resolve(EMBEDDED.setup) : fetch("/api/setup").then(r => r.json()),
  evaluate: EMBEDDED.evaluate ? Promise.resolve(EMBEDDED.evaluate)
    : fetch("/api/evaluate", { method: "POST", headers: { "Content-Type": "application/json" },
                               body: EARLY_BODY }).then(r => r.json()),
};

function el(tag, attrs = {}, text = null) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === "class") e.className = v; else e.setAttribute(k, v);
  }
  if (text !== null) e.textContent = text;
  return e;
}
const $ = id => document.getElementById(id);

function fmt(v, digits) {
  if (v === null || v === undefined || Number.isNaN(v)) return "—";
  return Number(v).toFixed(digits);
}
function signed(v, digits) {
  if (v === null || v === undefined || Number.isNaN(v)) return "—";
  // as compare prints a change: a sign only where it does not round to zero (never "-0")
  const s = Number(v).toFixed(digits);
  if (Number(s) === 0) return (0).toFixed(digits);
  return (Number(s) > 0 ? "+" : "") + s;
}
function short(v) { return String(Number(Number(v).toPrecision(6))); }

// ---------------------------------------------------------------- units
function unitOf(k) {
  if (!k.quantity || !k.units.length) return null;
  const want = state.unitChoice[k.quantity];
  return k.units.find(u => u[0] === want) || k.units[0];
}
function shown(k, si) {
  if (si === null || si === undefined) return null;
  const u = unitOf(k);
  return short(u ? si / u[1] : si);
}
function stepOf(k) {
  if (k.min_si === null || k.min_si === undefined || !(k.max_si > k.min_si)) return null;
  const u = unitOf(k), f = u ? u[1] : 1;
  const span = (k.max_si - k.min_si) / f;
  return Math.pow(10, Math.floor(Math.log10(span)) - 2);
}
function unitLabel(k) {
  const u = unitOf(k);
  if (u) return u[0].replace("*", "·");
  return k.kind === "added" ? "" : "–";
}
// the text sent for a field: a number in the unit shown, as "<number> <unit>" (the loader
// converts it, as it does any --set value); anything else as typed
function wireOf(k, text) {
  const t = text.trim(), n = Number(t), u = unitOf(k);
  if (t !== "" && Number.isFinite(n) && u && u[0] !== k.unit) return `${t} ${u[0]}`;
  return t;
}
function siOf(k, text) {
  const t = text.trim(), n = Number(t);
  if (t === "" || !Number.isFinite(n)) return null;
  const u = unitOf(k);
  return u ? n * u[1] : (k.kind === "added" ? null : n);
}

function buildUnits() {
  const root = $("units");
  root.textContent = "";
  root.appendChild(el("span", { class: "note" }, "units:"));
  const used = new Set(state.order.map(key => state.keys[key].quantity).filter(q => q));
  for (const [q, choices] of Object.entries(state.setup.units)) {
    if (!used.has(q) || choices.length < 2) continue;
    const sel = el("select", { "data-testid": "unit-" + q, "aria-label": q + " unit" });
    for (const [u] of choices) sel.appendChild(el("option", { value: u }, u.replace("*", "·")));
    sel.value = state.unitChoice[q] || choices[0][0];
    sel.addEventListener("change", () => {
      state.unitChoice[q] = sel.value;
      try { localStorage.setItem(UNIT_STORE, JSON.stringify(state.unitChoice)); } catch (e) { /* private mode */ }
      refreshFields();
    });
    const lab = el("label", {}, q + " ");
    lab.appendChild(sel);
    root.appendChild(lab);
  }
}

// ---------------------------------------------------------------- setup fields
function variant() { return state.variants[state.active]; }

function buildFields() {
  const root = $("fields");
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
      state.order.push(k.key);
      fs.appendChild(buildField(k));
    }
    axleDiv.appendChild(fs);
  }
}

function buildField(k) {
  const row = el("div", { class: "field", "data-key": k.key });
  const label = el("label", { class: "key", for: "f-" + k.key, title: k.key + (k.unit ? ` (file unit ${k.unit})` : " (dimensionless)") },
                   k.kind === "added" ? k.key : k.label);
  const input = el("input", { type: "text", id: "f-" + k.key, "data-testid": "field-" + k.key, spellcheck: "false" });
  const unit = el("span", { class: "unit", "data-testid": "unit-of-" + k.key, title: k.unit ? "" : "dimensionless" }, unitLabel(k));
  row.append(label, input, unit);
  let slider = null;
  if (k.min_si !== null && k.min_si !== undefined && k.max_si > k.min_si) {
    slider = el("input", { type: "range", tabindex: "-1", "aria-label": k.key + " slider" });
    slider.addEventListener("input", () => { input.value = slider.value; onEdit(k.key, false); });
    slider.addEventListener("change", () => onEdit(k.key, true));
    row.appendChild(slider);
  } else {
    row.appendChild(el("span"));
  }
  const reset = el("button", { type: "button", class: "reset", tabindex: "-1", title: "back to the base value",
                               "data-testid": "reset-" + k.key }, "↺");
  reset.addEventListener("click", () => { input.value = baseText(k); onEdit(k.key, true); });
  row.appendChild(reset);
  row.appendChild(el("span", { class: "base" }));
  if (k.inventory && k.inventory.length) {
    const sel = el("select", { class: "parts", "data-testid": "parts-" + k.key, tabindex: "-1", "aria-label": k.key + " parts" });
    sel.appendChild(el("option", { value: "" }, `inventory (${k.inventory.length} parts; PgUp/PgDn)`));
    k.inventory.forEach(([text], i) => sel.appendChild(el("option", { value: String(i) }, text)));
    sel.addEventListener("change", () => { if (sel.value !== "") pickPart(k, Number(sel.value)); });
    row.appendChild(sel);
  }
  row.appendChild(el("div", { class: "error", "data-testid": "error-" + k.key }));
  input.addEventListener("input", () => { syncSlider(k); onEdit(k.key, false); });
  input.addEventListener("change", () => onEdit(k.key, true));
  input.addEventListener("keydown", ev => onKey(k, ev));
  k.row = row; k.input = input; k.slider = slider; k.unitSpan = unit;
  return row;
}

function baseText(k) {
  if (k.kind === "added") return "";
  const s = shown(k, k.base_si);
  return s === null ? k.text : s;
}

function syncSlider(k) {
  if (!k.slider) return;
  const v = Number(k.input.value);
  if (Number.isFinite(v)) k.slider.value = v;
}

function refreshFields() {
  // the fields of the active variant, in the units chosen
  for (const key of Object.keys(state.keys)) {
    const k = state.keys[key], e = variant().edits[key];
    if (!k.input) continue;
    let text = baseText(k);
    if (e) text = e.si !== null ? shown(k, e.si) : e.text;
    k.input.value = text;
    k.unitSpan.textContent = unitLabel(k);
    if (k.slider) {
      const u = unitOf(k), f = u ? u[1] : 1;
      k.slider.min = k.min_si / f; k.slider.max = k.max_si / f; k.slider.step = stepOf(k);
      syncSlider(k);
    }
    const b = k.row.querySelector(".base");
    b.textContent = k.kind === "added" ? "not in the file" : `base ${baseText(k)} ${unitLabel(k) === "–" ? "(dimensionless)" : unitLabel(k)}`;
    k.row.classList.toggle("edited", !!e);
  }
  for (const e of document.querySelectorAll(".field .error")) e.textContent = "";
}

function onEdit(key, now) {
  const k = state.keys[key], text = k.input.value;
  const ed = variant().edits;
  if (text.trim() === baseText(k) && k.kind !== "added") delete ed[key];
  else if (k.kind === "added" && text.trim() === "") delete ed[key];
  else ed[key] = { text: text.trim(), wire: wireOf(k, text), si: siOf(k, text) };
  k.row.classList.toggle("edited", !!ed[key]);
  schedule(now ? 0 : 350);
}

function onKey(k, ev) {
  if (ev.key === "ArrowUp" || ev.key === "ArrowDown") {
    const step = stepOf(k);
    const v = Number(k.input.value);
    if (step === null || !Number.isFinite(v)) return;
    ev.preventDefault();
    const n = (ev.key === "ArrowUp" ? 1 : -1) * step * (ev.shiftKey ? 10 : 1);
    const digits = Math.max(0, -Math.floor(Math.log10(step)));
    k.input.value = String(Number((v + n).toFixed(digits)));
    syncSlider(k);
    onEdit(k.key, false);
  } else if ((ev.key === "PageUp" || ev.key === "PageDown") && k.inventory && k.inventory.length) {
    ev.preventDefault();
    const e = variant().edits[k.key];
    const cur = e ? e.si : k.base_si;
    const items = k.inventory.map((it, i) => [i, it[1]]).filter(it => it[1] !== null);
    let pick = null;
    if (ev.key === "PageUp") pick = items.find(it => it[1] > cur * (1 + 1e-9) + 1e-12);
    else pick = [...items].reverse().find(it => it[1] < cur * (1 - 1e-9) - 1e-12);
    if (pick) pickPart(k, pick[0]);
  } else if (ev.key === "Enter") {
    ev.preventDefault();
    onEdit(k.key, true);
  }
}

function pickPart(k, i) {
  const [text, si] = k.inventory[i];
  const ed = variant().edits;
  if (si !== null && Math.abs(si - k.base_si) <= 1e-12 * Math.max(1, Math.abs(si))) delete ed[k.key];
  else ed[k.key] = { text, wire: text, si };
  refreshFields();
  schedule(0);
}

function addKey() {
  const input = $("add-key");
  const key = input.value.trim();
  if (!key || state.keys[key]) { input.focus(); return; }
  const k = { key, text: "", kind: "added", unit: "", base: null, quantity: null, units: [], min_si: null, max_si: null,
              base_si: null, inventory: [], label: key };
  state.keys[key] = k;
  const row = buildField(k);
  row.classList.add("added");
  row.querySelector(".base").textContent = "not in the file";
  $("added").appendChild(row);
  input.value = "";
  k.input.focus();
}

// ---------------------------------------------------------------- variants, undo, history
function fieldsOf(v) {
  const out = {};
  for (const [key, e] of Object.entries(v.edits)) out[key] = e.wire;
  return out;
}
function snapshot() { return JSON.stringify({ variants: state.variants, active: state.active }); }

function commitSnapshot() {
  const now = snapshot();
  if (state.snap !== null && now !== state.snap) {
    state.undo.push(state.snap);
    if (state.undo.length > 100) state.undo.shift();
    state.redo = [];
  }
  state.snap = now;
  updateButtons();
}

function restore(snap) {
  const s = JSON.parse(snap);
  state.variants = s.variants;
  state.active = Math.min(s.active, state.variants.length - 1);
  state.snap = snap;
  buildVariantTabs();
  refreshFields();
  queueAll();
  updateButtons();
}

function undo() { if (state.undo.length) { state.redo.push(snapshot()); restore(state.undo.pop()); } }
function redo() { if (state.redo.length) { state.undo.push(snapshot()); restore(state.redo.pop()); } }

function updateButtons() {
  $("undo").disabled = !state.undo.length;
  $("redo").disabled = !state.redo.length;
}

function buildVariantTabs() {
  const root = $("variants");
  root.textContent = "";
  root.appendChild(el("span", { class: "note" }, "variants "));
  state.variants.forEach((v, i) => {
    const b = el("button", { type: "button", "data-testid": "variant-" + v.name,
                             title: `variant ${v.name}: ${Object.keys(v.edits).length} edited key(s)` }, v.name);
    if (i === state.active) b.classList.add("active");
    if (state.baseline === "variant:" + v.name) b.classList.add("baseline");
    b.addEventListener("click", () => { state.active = i; commitSnapshot(); buildVariantTabs(); refreshFields(); render(); });
    root.appendChild(b);
  });
  const sel = $("baseline");
  const cur = state.baseline;
  sel.textContent = "";
  sel.appendChild(el("option", { value: "" }, `base file (${state.setup.file})`));
  for (const v of state.variants) sel.appendChild(el("option", { value: "variant:" + v.name }, "variant " + v.name));
  for (const f of state.setup.files) {
    if (f !== state.setup.file) sel.appendChild(el("option", { value: "file:" + f }, f));
  }
  sel.value = cur;
  if (sel.value !== cur) { state.baseline = ""; sel.value = ""; }
  editsLine();
}

function addVariant() {
  const used = new Set(state.variants.map(v => v.name));
  let name = null;
  for (let i = 0; i < 26 && name === null; i++) { const c = String.fromCharCode(65 + i); if (!used.has(c)) name = c; }
  if (name === null) return;
  state.variants.push({ name, edits: JSON.parse(JSON.stringify(variant().edits)) });
  state.active = state.variants.length - 1;
  commitSnapshot();
  buildVariantTabs();
  refreshFields();
  queueAll();
}

function baselineSpec() {
  const b = state.baseline;
  if (b.startsWith("file:")) return { file: b.slice(5) };
  if (b.startsWith("variant:")) {
    const v = state.variants.find(x => x.name === b.slice(8));
    return v ? { fields: fieldsOf(v) } : null;
  }
  return null;
}

function editsLine() {
  const parts = state.variants.map(v => {
    const f = fieldsOf(v), n = Object.keys(f).length;
    return `${v.name}: ` + (n ? Object.entries(f).map(([k, w]) => `${k}=${w}`).join(", ") : "no edits");
  });
  const b = state.baseline ? `against ${state.baseline.replace(":", " ")}` : "against the base file";
  $("edits-line").textContent = parts.join(" | ") + " — " + b;
}

function pushHistory(name, res) {
  const fields = fieldsOf(state.variants.find(v => v.name === name) || { edits: {} });
  const edits = state.variants.find(v => v.name === name)?.edits || {};
  const label = `${new Date().toLocaleTimeString()} ${name}: ${headlineText(res)} (${Object.keys(fields).length} edit(s))`;
  const last = state.history[0];
  if (last && JSON.stringify(last.edits) === JSON.stringify(edits) && last.name === name) return;
  state.history.unshift({ name, edits: JSON.parse(JSON.stringify(edits)), label });
  state.history = state.history.slice(0, 16);
  const sel = $("history");
  sel.textContent = "";
  sel.appendChild(el("option", { value: "" }, `recent runs (${state.history.length})…`));
  state.history.forEach((h, i) => sel.appendChild(el("option", { value: String(i) }, h.label)));
}

function fromHistory(i) {
  const h = state.history[i];
  if (!h) return;
  variant().edits = JSON.parse(JSON.stringify(h.edits));
  commitSnapshot();
  refreshFields();
  schedule(0);
}

// ---------------------------------------------------------------- evaluation
function testSpec() {
  return { mode: $("test-mode").value, value: Number($("test-value").value), ay_g: Number($("test-ay").value) };
}

function requestOf(v) {
  return { fields: fieldsOf(v), test: testSpec(), baseline: baselineSpec() };
}

function schedule(ms) {
  clearTimeout(state.timer);
  // a variant taken as the baseline changes every other variant's answer
  state.timer = setTimeout(() => {
    commitSnapshot(); editsLine();
    if (state.baseline.startsWith("variant:")) queueAll(); else queueActive();
  }, ms);
}

function queueActive() { enqueue(variant().name, true); }
function queueAll() {
  enqueue(variant().name, true);
  for (const v of state.variants) enqueue(v.name, false);
}
function enqueue(name, first) {
  state.queue = state.queue.filter(n => n !== name);
  if (first) state.queue.unshift(name); else state.queue.push(name);
  pump();
}

async function post(url, body) {
  const r = await fetch(url, { method: "POST", headers: { "Content-Type": "application/json" },
                               body: JSON.stringify(body) });
  return r.json();
}

async function pump() {
  if (state.busy || !state.queue.length) return;
  const name = state.queue.shift();
  const v = state.variants.find(x => x.name === name);
  if (!v) { pump(); return; }
  const req = requestOf(v), sig = JSON.stringify(req);
  const have = state.results[name];
  if (have && have.sig === sig && name !== variant().name) { pump(); return; }
  state.busy = true;
  const t0 = performance.now();
  if (name === variant().name) setStatus(`${name}: computing…`, "computing");
  let res;
  try {
    if (EARLY.evaluate !== null && sig === EARLY_BODY) res = await EARLY.evaluate;
    else res = await post("/api/evaluate", req);
    EARLY.evaluate = null;
  } catch (e) {
    res = { ok: false, errors: {}, message: "no answer from the server: " + e };
  }
  state.busy = false;
  const stillSame = JSON.stringify(requestOf(v)) === sig;
  if (stillSame) {
    const isActive = name === variant().name;
    if (res.ok) {
      state.results[name] = { res, sig, failed: null };
      pushHistory(name, res);
    } else if (res.failed) {
      state.results[name] = { res: state.results[name]?.res || null, sig, failed: res };
    }
    if (isActive) {
      const tr0 = performance.now();
      showErrors(res);
      render();
      document.body.dataset.renderMs = String(Math.round(performance.now() - tr0));
      const dt = (performance.now() - t0) / 1000;
      if (res.ok) {
        const n = Object.keys(res.overrides).length;
        setStatus(`${name}: updated in ${dt.toFixed(2)} s (server ${res.compute_s.toFixed(2)} s${res.cached ? ", cached" : ""}); `
                  + `${n} edited key(s)` + (n ? ": " + Object.entries(res.overrides).map(([k, w]) => `${k}=${w}`).join(", ") : ""), "done");
        if (state.firstResultsMs === null) {
          state.firstResultsMs = performance.now();
          document.body.dataset.firstResultsMs = String(Math.round(state.firstResultsMs));
          setTimeout(loadPlotly, 0);
        }
      } else if (res.failed) {
        setStatus(`${name}: the edited car did not converge at the reference point (see above)`, "failed");
      } else {
        markStale(true);
        setStatus(`${name}: not applied: ` + (res.message || "a value was refused (see the field)")
                  + " — the results shown are of the last good setup", "refused");
      }
    }
  } else {
    enqueue(name, name === variant().name);
  }
  pump();
}

function setStatus(text, kind) {
  const s = $("status");
  s.textContent = text;
  s.dataset.state = kind;
}

function showErrors(res) {
  for (const e of document.querySelectorAll(".field .error")) e.textContent = "";
  for (const [key, msg] of Object.entries(res.errors || {})) {
    const e = document.querySelector(`[data-testid="error-${CSS.escape(key)}"]`);
    if (e) e.textContent = msg;
  }
  const g = $("general-error");
  const general = !res.ok && !res.failed && !res.test_error && res.message;
  g.hidden = !general;
  g.textContent = general || "";
  $("test-error").textContent = res.test_error ? res.message : "";
}

function markStale(stale) {
  for (const id of ["metrics", "derived", "corners", "balance", "axles"]) {
    const t = $(id);
    t.classList.toggle("stale", stale);
    if (stale) t.title = "last good setup, not this one"; else t.removeAttribute("title");
  }
  let note = $("stale-note");
  if (stale && !note) {
    note = el("p", { id: "stale-note", class: "stale-note", "data-testid": "stale-note" });
    $("reference").after(note);
  }
  if (note) {
    const r = state.results[variant().name];
    note.hidden = !stale;
    note.textContent = stale && r && r.res
      ? "shown: the last good setup (" + (Object.entries(r.res.overrides).map(([k, w]) => `${k}=${w}`).join(", ") || "no edits") + "), not the value just refused"
      : "";
  }
}

// ---------------------------------------------------------------- headline
// the verdict's deciding figures: the structured form when the audit gives one, else derived
// from the reference-point metrics (one function, to be swapped for the audit's own fields)
function headlineOf(res) {
  // the audit's own structured verdict (turn's sense, dead band applied): the page
  // repeats what `fourdof compare` decides, never a second judgement
  const v = res.balance_verdict;
  if (v) {
    const figs = [v.headline];
    const dp = v.front_share_change_points;
    if (dp !== null && dp !== undefined && Math.abs(dp) >= 100 * v.dead_band.front_share) {
      figs.push(`front share of lateral LT ${signed(dp, 2)} pp`);
    }
    return { direction: v.direction, figures: figs,
             text: v.direction === "none" ? "no measurable change" : `toward ${v.direction}` };
  }
  const d = String(res.direction || "");
  const dir = d.includes("understeer") ? "understeer" : d.includes("oversteer") ? "oversteer" : "none";
  return { direction: dir, text: d || "no measurable change", figures: [] };
}
function headlineText(res) { const h = headlineOf(res); return `${h.text}, ${h.figures.join(", ")}`; }

// ---------------------------------------------------------------- rendering
function current() {
  // the variants with a result, in order: [{name, color, res, failed}]
  return state.variants.map((v, i) => ({ v, i, r: state.results[v.name] }))
    .filter(x => x.r && (x.r.res || x.r.failed))
    .map(x => ({ name: x.v.name, color: COLORS[x.i % COLORS.length], res: x.r.failed ? null : x.r.res, last: x.r.res,
                 failed: x.r.failed, active: x.i === state.active, stale: x.r.sig !== JSON.stringify(requestOf(x.v)) }));
}

function render() {
  const all = current();
  const act = all.find(x => x.active);
  const ok = all.filter(x => x.res);
  if (!act) return;
  // the baseline's numbers: from a converged answer (a failed variant's last one at worst)
  const ref = act.res || (ok[0] && ok[0].res) || act.last;
  $("failure").hidden = !act.failed;
  if (act.failed) {
    const f = act.failed.failed;
    $("failure").textContent = `Variant ${act.name} NOT CONVERGED — ${f.cause}: ${f.detail}. Nothing of this variant is plotted for this setup.`;
    $("headline").textContent = "";
    $("verdict").dataset.direction = "none";
    $("verdict-text").textContent = "No verdict for this setup: the edited car did not converge at the reference point.";
    const conv = $("convergence");
    conv.textContent = "";
    conv.appendChild(el("p", { "data-testid": "conv-point" }, `Reference point: NOT converged — ${f.cause}: ${f.detail}`));
  }
  markStale(!!act.failed);
  clearTimeout(state.plotTimer);
  state.plotTimer = setTimeout(drawPlots, 0);
  if (!ref) return;
  if (act.res) {
    const h = headlineOf(act.res);
    const hl = $("headline");
    hl.textContent = "";
    hl.appendChild(el("span", { class: "variant" }, `${act.name} vs ${state.baseline ? state.baseline.replace(":", " ") : "base"}: `));
    hl.appendChild(el("span", { "data-testid": "headline-direction" }, h.text));
    hl.appendChild(el("span", { "data-testid": "headline-figures" }, " — " + h.figures.join(", ")));
    $("verdict").dataset.direction = h.direction;
    $("verdict-text").textContent = act.res.verdict;
  }
  $("reference").textContent = `${ref.test}; reference point ${ref.reference_ay_g.toFixed(3)} g`
    + (ref.reference_note ? ` (${ref.reference_note})` : "");
  table(ref, all);
  derived(act);
  if (act.res) { forcePath(act.res.edited_point, act.res.base_point); convergence(act.res); }
  ggSpeedFollowTest();
  ggMarkStale();
}

function metricRows() {
  // label, getter(res, which) -> number, digits ; the key rows first
  const at = (key, s = 1) => (res, w) => res.metrics[w][key] * s;
  const gr = key => (res, w) => res.gradients[w === "changed" ? "changed" : "base"][key];
  const lim = (res, w) => res.limit[w === "changed" ? "changed" : "base"].lateral_acceleration_g;
  const rows = [
    ["understeer angle δ − L/R [deg]", "understeer_angle_deg", at("understeer_angle_deg"), 4],
    ["steer [deg] (road wheel)", "steer_deg", at("steer_deg"), 3],
    ["front share of lateral LT [%]", "lateral_load_transfer_front_share", at("lateral_load_transfer_front_share", 100), 2],
    ["understeer gradient [deg/g]", "understeer_deg_per_g", gr("understeer_deg_per_g"), 4],
    ["limit lateral acceleration [g]", "limit", lim, 4],
    ["body slip [deg]", "body_slip_deg", at("body_slip_deg"), 3],
    ["roll front [deg]", "roll_front_deg", at("roll_front_deg"), 3],
    ["roll rear [deg]", "roll_rear_deg", at("roll_rear_deg"), 3],
  ];
  for (const c of CORNERS) rows.push([`load ${c} [N]`, `${c}_normal_load_N`, at(`${c}_normal_load_N`), 0]);
  for (const a of ["front", "rear"]) {
    for (const p of ["geometric", "elastic", "unsprung", "total"]) {
      rows.push([`${a} ${p} load transfer [N]`, `${a}_${p}_load_transfer_N`, at(`${a}_${p}_load_transfer_N`), 1]);
    }
  }
  rows.push(["roll gradient front [deg/g]", "roll_front_deg_per_g", gr("roll_front_deg_per_g"), 3],
            ["roll gradient rear [deg/g]", "roll_rear_deg_per_g", gr("roll_rear_deg_per_g"), 3],
            ["characteristic speed [m/s]", "characteristic_speed_m_s", gr("characteristic_speed_m_s"), 1]);
  return rows;
}

function row(table, cells, attrs = {}) {
  const tr = el("tr", attrs);
  cells.forEach((c, i) => tr.appendChild(el(i === 0 ? "th" : "td", {}, c)));
  table.appendChild(tr);
  return tr;
}

function table(ref, all) {
  const t = $("metrics");
  t.textContent = "";
  const head = ["", "base"];
  for (const x of all) head.push(x.name, "Δ " + x.name);
  row(t, head);
  for (const [label, key, get, d] of metricRows()) {
    const b = get(ref, "base");
    const tr = el("tr", { "data-metric": key });
    tr.appendChild(el("th", {}, label));
    tr.appendChild(el("td", { "data-testid": `base-${key}` }, fmt(b, d)));
    for (const x of all) {
      const c = x.res ? get(x.res, "changed") : null;
      const ch = c === null || c === undefined || b === null || b === undefined ? null : c - b;
      tr.appendChild(el("td", { "data-testid": `cell-${key}-${x.name}` }, fmt(c, d)));
      const td = el("td", { "data-testid": `change-${key}-${x.name}` }, ch === null ? "—" : signed(ch, d));
      if (ch !== null && Number(ch.toFixed(d)) !== 0) td.className = ch > 0 ? "up" : "down";
      if (x.active) td.dataset.testid2 = "active";
      tr.appendChild(td);
    }
    // the active variant's change keeps the plain test id too
    const act = all.find(x => x.active);
    if (act) {
      const td = tr.querySelector(`[data-testid="change-${CSS.escape(key)}-${CSS.escape(act.name)}"]`);
      if (td) td.setAttribute("data-testid", `change-${key}`), td.dataset.variant = act.name;
    }
    t.appendChild(tr);
  }
  const lb = ref.limit.base;
  const causes = ["limit cause", lb.cause];
  for (const x of all) causes.push(x.res ? x.res.limit.changed.cause : "—", "");
  row(t, causes, { "data-metric": "limit_cause" });
}

function derived(act) {
  const t = $("derived");
  t.textContent = "";
  const res = act.res;
  if (!res || !res.derived) return;
  const B = res.derived.base, C = res.derived.changed;
  row(t, ["", ...CORNERS.map(c => "base " + c), ...CORNERS.map(c => `${act.name} ${c}`)]);
  const corner = [["wheel rate [N/mm]", "wheel_rate_N_per_m", 2, 1e-3], ["ride rate with tyre [N/mm]", "ride_rate_N_per_m", 2, 1e-3],
                  ["ride frequency [Hz]", "ride_frequency_Hz", 2, 1], ["corner weight [kg]", "static_load_kg", 1, 1],
                  ["static camber [deg]", "static_camber_deg", 2, 1], ["static toe-in [deg]", "static_toe_in_deg", 2, 1]];
  for (const [label, key, d, s] of corner) {
    const tr = el("tr");
    tr.appendChild(el("th", {}, label));
    for (const [w, S] of [["base", B], ["changed", C]]) {
      for (const c of CORNERS) {
        const v = S.corners[c][key];
        const td = el("td", { "data-testid": `dv-${key}-${c}-${w}` }, v === null ? "—" : fmt(v * s, d));
        if (w === "changed" && v !== null && B.corners[c][key] !== null
            && fmt(v * s, d) !== fmt(B.corners[c][key] * s, d)) td.className = v > B.corners[c][key] ? "up" : "down";
        tr.appendChild(td);
      }
    }
    t.appendChild(tr);
  }
  const axle = [["roll stiffness front [N·m/deg]", S => S.axles.front.roll_stiffness_N_m_per_deg, 0, "roll_front"],
                ["roll stiffness rear [N·m/deg]", S => S.axles.rear.roll_stiffness_N_m_per_deg, 0, "roll_rear"],
                ["front share of roll stiffness [%]", S => S.roll_stiffness_front_share === null ? null : 100 * S.roll_stiffness_front_share, 1, "roll_share"],
                ["cross weight FR+RL [%]", S => 100 * S.mass.cross_weight_fraction, 2, "cross"],
                ["front weight [%]", S => 100 * S.mass.front_weight_fraction, 2, "front_weight"]];
  for (const [label, get, d, id] of axle) {
    const tr = el("tr");
    tr.appendChild(el("th", {}, label));
    const b = get(B), c = get(C);
    tr.appendChild(el("td", { colspan: "4", "data-testid": `dv-${id}-base` }, fmt(b, d)));
    const td = el("td", { colspan: "4", "data-testid": `dv-${id}-changed` }, fmt(c, d));
    if (b !== null && c !== null && fmt(b, d) !== fmt(c, d)) td.className = c > b ? "up" : "down";
    tr.appendChild(td);
    t.appendChild(tr);
  }
}

// ---------------------------------------------------------------- force path
function forcePath(p, b) {
  const t = $("corners");
  t.textContent = "";
  row(t, ["", ...CORNERS]);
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
    if (key === null) row(t, [label, ...CORNERS.map(c => fmt(b.corners[c].normal_load_N, d))]);
    else row(t, [label, ...CORNERS.map(c => fmt(p.corners[c][key] * s, d))]);
  }
  const bal = $("balance");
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
  const ax = $("axles");
  ax.textContent = "";
  row(ax, ["", "front", "rear", "front (base)", "rear (base)"]);
  for (const part of ["geometric", "elastic", "unsprung", "total"]) {
    row(ax, [`${part} load transfer [N]`, fmt(p.axles.front.load_transfer_N[part], 1), fmt(p.axles.rear.load_transfer_N[part], 1),
             fmt(b.axles.front.load_transfer_N[part], 1), fmt(b.axles.rear.load_transfer_N[part], 1)]);
  }
  for (const [label, key, d] of [["roll stiffness [N m/deg]", "roll_stiffness_N_m_per_deg", 1],
                                 ["  of which springs", "spring_roll_stiffness_N_m_per_deg", 1],
                                 ["  of which bar", "bar_roll_stiffness_N_m_per_deg", 1],
                                 ["roll-centre height [mm]", "roll_centre_height_m", 1]]) {
    const s = key === "roll_centre_height_m" ? 1000 : 1;
    row(ax, [label, fmt(p.axles.front[key] * s, d), fmt(p.axles.rear[key] * s, d),
             fmt(b.axles.front[key] * s, d), fmt(b.axles.rear[key] * s, d)]);
  }
  row(ax, ["front share of lateral LT [%]", fmt(100 * p.balance.lateral_load_transfer_front_share, 2), "",
           fmt(100 * b.balance.lateral_load_transfer_front_share, 2), ""]);
}

function convergence(res) {
  const c = res.edited_point.convergence, s = res.edited_curve.convergence, lim = res.edited_curve.limit;
  const div = $("convergence");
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
  if (ev.length) div.appendChild(el("p", {}, "Events: " + ev.map(e => `${e.event} from ${fmt(e.lateral_acceleration_g, 3)} g`).join("; ")));
}

// ---------------------------------------------------------------- plots
function curves() {
  // [{name, color, curve, base}] : the baseline's curve, then each variant that has one
  const all = current().filter(x => x.res && !x.failed);
  if (!all.length) {
    // no variant has a converged answer: the baseline alone, from the last one there was
    const last = state.variants.map(v => state.results[v.name]).find(r => r && r.res);
    return last ? [{ name: "base", color: BASE_COLOR, curve: last.res.base_curve, base: true, ref: last.res.reference_ay_g }] : [];
  }
  const ref = (all.find(x => x.active) || all[0]).res;
  const out = [{ name: "base", color: BASE_COLOR, curve: ref.base_curve, base: true, ref: ref.reference_ay_g }];
  for (const x of all) out.push({ name: x.name, color: x.color, curve: x.res.edited_curve, base: false, active: x.active });
  return out;
}

function marks(cs, ref) {
  const shapes = [], ann = [];
  if (ref) {
    shapes.push({ type: "line", x0: ref, x1: ref, yref: "paper", y0: 0, y1: 1, line: { color: "#444", width: 1.5 } });
    ann.push({ x: ref, y: 0, yref: "paper", text: `ref ${ref.toFixed(2)} g`, showarrow: false, xanchor: "left", yanchor: "bottom", font: { size: 10 } });
  }
  cs.forEach((c, i) => {
    const x = c.curve.limit.lateral_acceleration_g;
    shapes.push({ type: "line", x0: x, x1: x, yref: "paper", y0: 0, y1: 1, line: { color: c.color, width: 1, dash: "dot" } });
    ann.push({ x, y: 0.95 - 0.09 * i, yref: "paper", text: `${c.name} limit ${x.toFixed(3)}`, showarrow: false,
               xanchor: "right", font: { size: 9, color: c.color }, bgcolor: "rgba(255,255,255,0.7)" });
  });
  return { shapes, annotations: ann };
}

function belowLimitRange(cs, key, scale = 1) {
  // the y range of every curve below 90 % of its own limit (the spike at the limit left out)
  let lo = Infinity, hi = -Infinity;
  for (const c of cs) {
    const lim = Math.abs(c.curve.limit.lateral_acceleration_g);
    c.curve.ay_g.forEach((ay, i) => {
      const y = c.curve[key][i] * scale;
      if (Math.abs(ay) <= 0.9 * lim && Number.isFinite(y)) { lo = Math.min(lo, y); hi = Math.max(hi, y); }
    });
  }
  if (!Number.isFinite(lo)) return undefined;
  const pad = 0.08 * Math.max(hi - lo, 1e-6);
  return [lo - pad, hi + pad];
}

function lineTraces(cs, key, label, scale = 1, dash = null) {
  return cs.map(c => ({ x: c.curve.ay_g, y: c.curve[key].map(v => v * scale), name: `${c.name} ${label}`.trim(), mode: "lines",
                        line: { color: c.color, dash: dash || (c.base ? "dash" : "solid"), width: c.active ? 2.5 : 1.5 } }));
}

function plot(id, traces, title, ytitle, cs, extra = {}) {
  if (typeof Plotly === "undefined") return;
  const ref = cs.length ? cs[0].ref : null;
  const m = marks(cs, ref);
  Plotly.react(id, traces, {
    title: { text: title, font: { size: 12 } }, margin: { l: 50, r: 8, t: 26, b: 34 },
    xaxis: { title: { text: "a_y [g]" } }, yaxis: { title: { text: ytitle }, ...(extra.yaxis || {}) },
    showlegend: true, legend: extra.legend || { font: { size: 9 } }, shapes: m.shapes, annotations: m.annotations,
  }, { displayModeBar: false, responsive: true });
}

function interp(xs, ys, x) {
  if (!xs.length || x < xs[0] || x > xs[xs.length - 1]) return null;
  for (let i = 1; i < xs.length; i++) {
    if (x <= xs[i]) {
      const t = (x - xs[i - 1]) / ((xs[i] - xs[i - 1]) || 1);
      return ys[i - 1] + t * (ys[i] - ys[i - 1]);
    }
  }
  return ys[ys.length - 1];
}

function drawPlots() {
  if (typeof Plotly === "undefined") return;
  drawGG();
  const cs = curves();
  if (!cs.length) return;
  plot("plot-understeer", lineTraces(cs, "understeer_angle_deg", ""), "Understeer angle vs a_y (grey: reference)",
       "δ − L/R [deg]", cs, { yaxis: { range: belowLimitRange(cs, "understeer_angle_deg") },
                              legend: { orientation: "h", y: -0.18, font: { size: 9 } } });
  plot("plot-steer", lineTraces(cs, "steer_deg", ""), "Road-wheel steer vs a_y", "steer [deg]", cs,
       { yaxis: { range: belowLimitRange(cs, "steer_deg") } });
  const base = cs[0].curve, delta = [];
  for (const c of cs.slice(1)) {
    const xs = c.curve.ay_g.filter(x => interp(base.ay_g, base.ay_g, x) !== null);
    delta.push({ x: xs, y: xs.map(x => interp(c.curve.ay_g, c.curve.understeer_angle_deg, x) - interp(base.ay_g, base.understeer_angle_deg, x)),
                 name: `${c.name} Δ understeer angle [deg]`, mode: "lines", line: { color: c.color } });
    delta.push({ x: xs, y: xs.map(x => 100 * (interp(c.curve.ay_g, c.curve.front_share, x) - interp(base.ay_g, base.front_share, x))),
                 name: `${c.name} Δ front LT share [pp]`, mode: "lines", line: { color: c.color, dash: "dash" }, yaxis: "y2" });
  }
  if (typeof Plotly !== "undefined") {
    const m = marks(cs, cs[0].ref);
    Plotly.react("plot-delta", delta, {
      title: { text: "Variant − base vs a_y", font: { size: 12 } }, margin: { l: 50, r: 45, t: 26, b: 34 },
      xaxis: { title: { text: "a_y [g]" } }, yaxis: { title: { text: "Δ understeer angle [deg]" } },
      yaxis2: { title: { text: "Δ front LT share [pp]" }, overlaying: "y", side: "right" },
      legend: { font: { size: 9 } }, shapes: m.shapes, annotations: m.annotations,
    }, { displayModeBar: false, responsive: true });
  }
  plot("plot-roll", [...lineTraces(cs, "roll_front_deg", "front"), ...lineTraces(cs, "roll_rear_deg", "rear", 1, "dot")],
       "Roll per axle (rear dotted)", "roll [deg]", cs);
  const loads = [];
  for (const c of CORNERS) {
    cs.forEach((x, i) => loads.push({ x: x.curve.ay_g, y: x.curve[`load_${c}_N`], name: `${c} ${x.name}`, mode: "lines",
                                       line: { color: CORNER_COLORS[c], dash: x.base ? "dash" : (i === 1 ? "solid" : "dot"), width: x.active ? 2.2 : 1.4 } }));
  }
  plot("plot-loads", loads, "Wheel loads (base dashed)", "Fz [N]", cs);
  const lt = [];
  for (const [part, dash] of [["geometric", "dot"], ["elastic", "solid"], ["unsprung", "dash"]]) {
    for (const x of cs) lt.push({ x: x.curve.ay_g, y: x.curve[`front_${part}_N`], name: `${x.name} front ${part}`, mode: "lines",
                                  line: { color: x.color, dash } });
  }
  plot("plot-lt", lt, "Front load-transfer split", "ΔFz [N]", cs);
  plot("plot-share", lineTraces(cs, "front_share", "", 100), "Front share of lateral load transfer", "front share [%]", cs);
  splitBars(cs);
}

function splitBars(cs) {
  const all = current().filter(x => x.res && !x.failed);
  const ref = all.length ? (all.find(x => x.active) || all[0]).res : null;
  if (!ref) return;
  const parts = ["geometric", "elastic", "unsprung"];
  const x = [], names = [];
  for (const a of ["front", "rear"]) for (const p of parts) { names.push(`${a}_${p}_load_transfer_N`); x.push(`${a} ${p}`); }
  const traces = [{ type: "bar", name: "base", x, y: names.map(k => ref.metrics.base[k]), marker: { color: BASE_COLOR } }];
  for (const v of all) traces.push({ type: "bar", name: v.name, x, y: names.map(k => v.res.metrics.changed[k]), marker: { color: v.color } });
  Plotly.react("plot-split", traces, {
    title: { text: `Load-transfer split per axle at ${ref.reference_ay_g.toFixed(2)} g`, font: { size: 12 } },
    margin: { l: 50, r: 8, t: 26, b: 55 }, barmode: "group", yaxis: { title: { text: "ΔFz [N]" } }, legend: { font: { size: 9 } },
  }, { displayModeBar: false, responsive: true });
}

// ---------------------------------------------------------------- yaw moment diagram
async function yawMomentDiagram() {
  const st = $("ymd-status");
  const v = variant(), speed = Number($("ymd-speed").value);
  st.textContent = `variant ${v.name}: computing…`;
  st.dataset.state = "computing";
  const res = await post("/api/ymd", { fields: fieldsOf(v), speed_m_s: speed });
  if (!res.ok) { st.textContent = "not computed: " + res.message; st.dataset.state = "refused"; return; }
  const L = res.limit;
  st.textContent = `variant ${v.name} at ${res.speed_m_s} m/s: maximum a_y ${fmt(L.max_ay_g, 3)} g, C_N there ${signed(L.C_N_at_max_ay, 4)}`
    + (L.trim_max_ay_g !== null && L.trim_max_ay_g !== undefined ? `; trim limit ${fmt(L.trim_max_ay_g, 3)} g` : "")
    + (res.failed_points ? `; ${res.failed_points} point(s) failed (not drawn)` : "");
  st.dataset.state = "done";
  if (typeof Plotly === "undefined") return;
  const ay = res.lateral_acceleration_g, cn = res.yaw_moment_coefficient, traces = [];
  res.steer_deg.forEach((d, j) => traces.push({ x: ay.map(r => r[j]), y: cn.map(r => r[j]), mode: "lines", showlegend: j === 0,
                                                name: "constant steer", line: { color: "#1f77b4", width: 1 } }));
  res.body_slip_deg.forEach((b, i) => traces.push({ x: ay[i], y: cn[i], mode: "lines", showlegend: i === 0,
                                                    name: "constant body slip", line: { color: "#d62728", width: 1, dash: "dot" } }));
  traces.push({ x: res.trim.lateral_acceleration_g, y: res.trim.yaw_moment_coefficient, mode: "markers",
                name: "trim (ΣMz = 0)", marker: { color: "#111", size: 5 } });
  Plotly.react("plot-ymd", traces, {
    title: { text: `Yaw moment diagram, variant ${v.name}, ${res.speed_m_s} m/s`, font: { size: 12 } },
    margin: { l: 55, r: 8, t: 26, b: 34 }, xaxis: { title: { text: "a_y [g]" } },
    yaxis: { title: { text: "C_N = ΣMz / (W L)" } }, legend: { font: { size: 9 } },
  }, { displayModeBar: false, responsive: true });
}

// ---------------------------------------------------------------- g-g envelope
// the cause kinds of fourdof.solver.diagnosis, one colour each (others grey)
const CAUSE_COLORS = {
  "front axle saturation": "#1f77b4", "rear axle saturation": "#ff7f0e", "inside-wheel lift": "#d62728",
  "travel limit": "#8c564b", "solver failure": "#000000", "cap": "#7f7f7f", "no steady state": "#bcbd22",
  "speed cap": "#17becf", "non-physical solution": "#e377c2", "front lock": "#2ca02c", "rear lock": "#9467bd",
  "driven-wheel spin": "#b8860b", "power limit": "#c71585", "brake torque limit": "#008b8b",
};
// the figures of the g-g table: label, metric key, digits
const GG_ROWS = [["braking limit [g]", "max_braking_g", 3], ["lateral limit, left [g]", "max_lateral_g", 3],
                 ["lateral limit, right [g]", "max_lateral_right_g", 3], ["drive limit [g]", "max_drive_g", 3],
                 ["lateral at 0.5 g braking [g]", "lateral_at_braking_g", 3], ["g-g area [g²]", "gg_area_g2", 3]];

// the page's test speed [m/s]: a constant-speed test's value; on a constant radius the
// baseline's speed at the reference point of the active variant's last answer
function testSpeed() {
  if ($("test-mode").value === "constant_speed") {
    const v = Number($("test-value").value);
    return Number.isFinite(v) ? { v, how: "the constant-speed test's" } : null;
  }
  const r = state.results[variant().name];
  const p = r && r.res && r.res.base_point;
  const v = p && p.operating_point ? p.operating_point.speed_m_s : null;
  return v ? { v: Number(v.toFixed(2)), how: "the baseline's at the reference point" } : null;
}

function ggSpeedFollowTest() {
  const input = $("gg-speed");
  const t = testSpeed();
  if (t) input.title = `the test's speed: ${t.v} m/s (${t.how}); type another to override`;
  if (input.dataset.user === "1" || !t) return;
  input.value = String(t.v);
}

// the variants the g-g is asked for: the active one, or every variant
function ggVariants() { return $("gg-all").checked ? state.variants.slice() : [variant()]; }
function ggRequest(v) {
  return { fields: fieldsOf(v), speed_m_s: Number($("gg-speed").value),
           directions: Number($("gg-directions").value), baseline: baselineSpec() };
}
function ggSig() { return JSON.stringify(ggVariants().map(v => [v.name, ggRequest(v)])); }

function ggMarkStale() {
  const g = state.gg;
  if (!g) return;
  const stale = ggSig() !== g.sig;
  for (const id of ["gg-table", "plot-gg", "gg-verdict"]) $(id).classList.toggle("stale", stale);
  $("gg-status").textContent = g.status + (stale ? " — the setup, baseline or speed has changed since: compute again" : "");
  $("gg-status").dataset.state = stale ? "stale" : "done";
}

async function computeGG() {
  const st = $("gg-status"), btn = $("gg-button");
  const vs = ggVariants(), sig = ggSig();
  const against = state.baseline ? state.baseline.replace(":", " ") : "the base file";
  btn.disabled = true;
  const done = [];
  let total = 0, solves = 0;
  for (const v of vs) {  // one at a time: the server computes one g-g at a time anyway
    const req = ggRequest(v);
    st.textContent = `variant ${v.name} and ${against}: computing the g-g at ${req.speed_m_s} m/s, ${req.directions} directions…`;
    st.dataset.state = "computing";
    let res;
    try { res = await post("/api/gg", req); } catch (e) { res = { ok: false, message: "no answer from the server: " + e }; }
    if (!res.ok) {
      btn.disabled = false;
      st.textContent = `g-g of variant ${v.name} not computed: ` + res.message;
      st.dataset.state = "refused";
      return;
    }
    const i = state.variants.findIndex(x => x.name === v.name);
    done.push({ name: v.name, color: COLORS[(i < 0 ? 0 : i) % COLORS.length], res });
    total += res.compute_s; solves += res.solves;
  }
  btn.disabled = false;
  const r0 = done[0].res;
  state.gg = { sig, against, variants: done, base: r0.base, speed: r0.speed_m_s, directions: r0.directions,
               status: `${done.map(d => "variant " + d.name).join(", ")} against ${against} at ${r0.speed_m_s} m/s, `
                       + `${r0.directions} directions: computed in ${total.toFixed(1)} s (${solves} solves)` };
  $("gg-csv").disabled = false;
  const verdict = $("gg-verdict");
  verdict.textContent = "";
  for (const d of done) {
    verdict.appendChild(el("div", { "data-testid": `gg-verdict-${d.name}` },
                           (done.length > 1 ? `${d.name}: ` : "") + d.res.verdict));
  }
  ggTable(done);
  ggMarkStale();
  drawGG();
}

function ggTable(done) {
  const t = $("gg-table");
  t.textContent = "";
  const h = el("tr");
  h.appendChild(el("th", {}, ""));
  h.appendChild(el("th", {}, "baseline"));
  for (const d of done) { h.appendChild(el("th", {}, "variant " + d.name)); h.appendChild(el("th", {}, "change")); }
  t.appendChild(h);
  const one = done.length === 1;
  for (const [label, key, dg] of GG_ROWS) {
    const tr = el("tr");
    tr.appendChild(el("th", {}, label));
    tr.appendChild(el("td", { "data-testid": `gg-base-${key}` }, fmt(done[0].res.metrics[key].base, dg)));
    for (const d of done) {
      const m = d.res.metrics[key], tail = one ? "" : "-" + d.name;
      tr.appendChild(el("td", { "data-testid": `gg-edited-${key}${tail}` }, fmt(m.changed, dg)));
      const c = el("td", { "data-testid": `gg-change-${key}${tail}` }, signed(m.change, dg));
      if (m.change !== null && Math.abs(m.change) >= 0.5 * Math.pow(10, -dg)) c.className = m.change > 0 ? "up" : "down";
      tr.appendChild(c);
    }
    t.appendChild(tr);
  }
  const tr = el("tr");
  tr.appendChild(el("th", {}, "directions whose cause changed"));
  tr.appendChild(el("td", {}, ""));
  for (const d of done) {
    const moved = d.res.rows.filter(r => r.cause_changed).length;
    tr.appendChild(el("td", { colspan: "2", "data-testid": `gg-moved${one ? "" : "-" + d.name}` }, `${moved} of ${d.res.rows.length}`));
  }
  t.appendChild(tr);
}

function drawGG() {
  const g = state.gg;
  if (!g || typeof Plotly === "undefined") return;
  const traces = [], seen = new Set();
  // the variants first, so that the legend's cause markers are their (filled) ones
  const cars = g.variants.map(d => [d.res.edited, `variant ${d.name}`, { color: d.color, width: 2.2 }, "circle"]);
  cars.push([g.base, `baseline (${g.against})`, { color: BASE_COLOR, dash: "dash", width: 1.6 }, "circle-open"]);
  // the polygons through the directions in order, closed (first in the legend), then the points
  for (const [env, label, line] of cars) {
    traces.push({ x: [...env.ay_g, env.ay_g[0]], y: [...env.ax_g, env.ax_g[0]], mode: "lines", name: label, line, hoverinfo: "skip" });
  }
  for (const [env, label, , symbol] of cars) {
    for (const k of [...new Set(env.cause)]) {
      const idx = env.cause.map((c, i) => (c === k ? i : -1)).filter(i => i >= 0);
      const col = CAUSE_COLORS[k] || "#999999";
      traces.push({ x: idx.map(i => env.ay_g[i]), y: idx.map(i => env.ax_g[i]), mode: "markers", type: "scatter",
                    name: k, legendgroup: k, showlegend: !seen.has(k),
                    marker: { color: col, size: symbol === "circle" ? 8 : 9, symbol, line: { width: 1.5, color: col } },
                    text: idx.map(i => `${label}, θ ${env.theta_deg[i]}°: ${fmt(env.rho_g[i], 3)} g — ${env.cause_text[i]}`),
                    hoverinfo: "text" });
      seen.add(k);
    }
  }
  const names = g.variants.map(d => d.name).join(", ");
  Plotly.react("plot-gg", traces, {
    title: { text: `g-g at ${g.speed} m/s: baseline dashed, variant ${names} solid; points by cause`, font: { size: 12 } },
    margin: { l: 55, r: 8, t: 28, b: 40 },
    xaxis: { title: { text: "a_y [g] (left turn > 0)" }, zeroline: true },
    yaxis: { title: { text: "a_x [g] (drive > 0, braking < 0)" }, zeroline: true, scaleanchor: "x", scaleratio: 1 },
    legend: { font: { size: 9 } },
  }, { displayModeBar: false, responsive: true });
}

function exportGGCsv() {
  const g = state.gg;
  if (!g) return;
  const head = ["theta_deg", "baseline_ay_g", "baseline_ax_g", "baseline_rho_g", "baseline_cause"];
  for (const d of g.variants) head.push(`${d.name}_ay_g`, `${d.name}_ax_g`, `${d.name}_rho_g`, `${d.name}_cause`, `${d.name}_change_g`);
  const lines = [head.map(csvCell).join(",")];
  const b = g.base;
  b.theta_deg.forEach((t, i) => {
    const row = [t, b.ay_g[i], b.ax_g[i], b.rho_g[i], csvCell(b.cause[i])];
    for (const d of g.variants) {
      const e = d.res.edited;
      row.push(e.ay_g[i], e.ax_g[i], e.rho_g[i], csvCell(e.cause[i]), e.rho_g[i] - b.rho_g[i]);
    }
    lines.push(row.join(","));
  });
  lines.push("");
  lines.push(["figure", "baseline", ...g.variants.flatMap(d => [d.name, `${d.name}_change`])].map(csvCell).join(","));
  for (const [label, key] of GG_ROWS) {
    lines.push([csvCell(label), g.variants[0].res.metrics[key].base,
                ...g.variants.flatMap(d => [d.res.metrics[key].changed, d.res.metrics[key].change])].join(","));
  }
  for (const d of g.variants) lines.push(csvCell(`verdict ${d.name}`) + "," + csvCell(d.res.verdict));
  download(`${state.setup.name}_gg_${g.speed}mps.csv`, new Blob([lines.join("\n") + "\n"], { type: "text/csv" }));
}

// ---------------------------------------------------------------- export
function download(name, blob) {
  const a = el("a", { href: URL.createObjectURL(blob), download: name });
  document.body.appendChild(a);
  a.click();
  setTimeout(() => { URL.revokeObjectURL(a.href); a.remove(); }, 1000);
}

function csvCell(s) { return /[",\n]/.test(s) ? `"${s.replace(/"/g, '""')}"` : s; }

function exportCsv() {
  const lines = [];
  for (const tr of $("metrics").querySelectorAll("tr")) {
    lines.push([...tr.children].map(c => csvCell(c.textContent.replace(/^—$/, ""))).join(","));
  }
  download(`${state.setup.name}_compare.csv`, new Blob([lines.join("\n") + "\n"], { type: "text/csv" }));
}

function exportPng(id) {
  if (typeof Plotly === "undefined") return;
  Plotly.downloadImage(id, { format: "png", filename: `${state.setup.name}_${id}`, width: 1000, height: 560 });
}

async function exportReport() {
  const st = $("save-status");
  st.textContent = "building the report…";
  const r = await fetch("/api/report", { method: "POST", headers: { "Content-Type": "application/json" },
                                         body: JSON.stringify(requestOf(variant())) });
  if (!r.ok) {
    const j = await r.json();
    st.textContent = "no report: " + j.message;
    st.dataset.state = "refused";
    return;
  }
  download(`${state.setup.name}_${variant().name}_report.html`, await r.blob());
  st.textContent = `report of variant ${variant().name} downloaded`;
  st.dataset.state = "saved";
}

// ---------------------------------------------------------------- save
async function save(overwrite) {
  const st = $("save-status");
  const name = $("save-name").value.trim();
  st.textContent = "saving…";
  const res = await post("/api/save", { name, fields: fieldsOf(variant()), overwrite });
  showErrors({ ok: res.ok, errors: res.errors || {} });
  if (res.ok && res.base_replaced) {
    window.location.reload();
  } else if (res.ok) {
    st.textContent = `saved ${res.name} (${res.edits} edited key(s)) beside the base file`;
    st.dataset.state = "saved";
    if (!state.setup.files.includes(res.name)) { state.setup.files.push(res.name); buildVariantTabs(); }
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
  try { state.unitChoice = JSON.parse(localStorage.getItem(UNIT_STORE) || "{}") || {}; } catch (e) { state.unitChoice = {}; }
  state.setup = await EARLY.setup;
  $("car-name").textContent = state.setup.name;
  $("car-file").textContent = state.setup.file;
  $("save-name").value = state.setup.file.replace(/\.toml$/, "") + "_edited.toml";
  const sel = $("test-mode");
  for (const [mode, label] of Object.entries(state.setup.tests)) {
    const o = el("option", { value: mode }, mode.replace("_", " "));
    o.dataset.label = label;
    sel.appendChild(o);
  }
  const d = state.setup.default_test;
  sel.value = d.mode;
  $("test-value").value = d.value;
  $("test-ay").value = d.ay_g;
  sel.addEventListener("change", () => {
    $("test-value-label").textContent = sel.selectedOptions[0].dataset.label;
    $("test-value").value = sel.value === "constant_speed" ? 25 : 50;
    queueAll();
  });
  for (const id of ["test-value", "test-ay"]) $(id).addEventListener("change", () => queueAll());
  $("test-form").addEventListener("submit", ev => { ev.preventDefault(); queueAll(); });
  $("save-button").addEventListener("click", () => save(false));
  $("add-button").addEventListener("click", addKey);
  $("add-key").addEventListener("keydown", ev => { if (ev.key === "Enter") addKey(); });
  $("add-variant").addEventListener("click", addVariant);
  $("baseline").addEventListener("change", () => { state.baseline = $("baseline").value; buildVariantTabs(); queueAll(); });
  $("undo").addEventListener("click", undo);
  $("redo").addEventListener("click", redo);
  $("reset-all").addEventListener("click", () => { variant().edits = {}; refreshFields(); schedule(0); });
  $("history").addEventListener("change", () => { const v = $("history").value; if (v !== "") fromHistory(Number(v)); $("history").value = ""; });
  $("csv").addEventListener("click", exportCsv);
  $("ymd-button").addEventListener("click", yawMomentDiagram);
  $("gg-button").addEventListener("click", computeGG);
  $("gg-csv").addEventListener("click", exportGGCsv);
  $("gg-speed").addEventListener("input", () => { $("gg-speed").dataset.user = $("gg-speed").value.trim() ? "1" : ""; ggMarkStale(); });
  $("gg-directions").addEventListener("change", ggMarkStale);
  $("gg-all").addEventListener("change", ggMarkStale);
  $("report").addEventListener("click", exportReport);
  for (const b of document.querySelectorAll("button.png")) b.addEventListener("click", () => exportPng(b.dataset.plot));
  document.addEventListener("keydown", ev => {
    if (!(ev.ctrlKey || ev.metaKey) || ev.target.tagName === "INPUT") return;
    if (ev.key === "z") { ev.preventDefault(); undo(); } else if (ev.key === "y") { ev.preventDefault(); redo(); }
  });
  buildFields();
  buildUnits();
  buildVariantTabs();
  refreshFields();
  state.snap = snapshot();
  updateButtons();
  document.body.dataset.fieldsReadyMs = String(Math.round(performance.now()));
  queueActive();
  setTimeout(loadPlotly, 4000);  // no results yet (a slow first audit): the plots' script anyway
}

// the plotting bundle is loaded and run only once the first results are
// on screen, and the plots are drawn then: the fields and tables never wait for it
function loadPlotly() {
  if (state.plotlyRequested) return;
  state.plotlyRequested = true;
  const s = el("script", { src: "/static/plotly-basic.min.js", id: "plotly-js" });
  s.addEventListener("load", () => {
    document.body.dataset.plotly = "1";
    // a plot follows its box when the table beside it grows or shrinks (more variants)
    const ro = new ResizeObserver(entries => {
      for (const e of entries) if (e.target.classList.contains("js-plotly-plot")) Plotly.Plots.resize(e.target);
    });
    for (const p of document.querySelectorAll(".plot")) ro.observe(p);
    setTimeout(() => {
      drawPlots();
      document.body.dataset.plotsMs = String(Math.round(performance.now()));
    }, 0);
  });
  document.head.appendChild(s);
}
document.addEventListener("DOMContentLoaded", start);
