// Simulate: how the episode ended, its score term by term, which of the user's goals hold,
// and tick by tick the node statuses, the running node (followed on the tree) and each
// failure's message beside its node. Log replays (log.js) step the same slider.

import { $, state, element } from "./state.js";
import { ask } from "./protocol.js";
import { renderTree } from "./tree.js";
import { logFrameText } from "./log.js";
import { recordAction } from "./record.js";

/// Runs the tree on screen once: the outcome, then the frames on the slider.
export async function simulate() {
  if (!state.tree) return;
  const tree = state.tree;
  const version = state.version;
  recordAction("simulate");
  const [outcome, replay] = await Promise.all([
    ask("simulate", { tree }),
    ask("replay", { tree, every: 2 }, "simulate"),
  ]);
  // An edit while the episode ran makes both answers stale.
  if (!outcome || !replay || version !== state.version) return;
  showOutcome(outcome);
  state.frames = replay.frames;
  state.log = null;
  const slider = $("slider");
  slider.max = Math.max(0, replay.frames.length - 1);
  slider.value = slider.max;
  await showFrame(Number(slider.value));
}

const ENDS = { success: "the root succeeded", failure: "the root failed", timeout: "out of ticks (timeout)" };

/// The episode's end, score with its terms and the goals (the `simulate` reply).
export function showOutcome(r) {
  const box = $("outcome");
  box.innerHTML = "";
  const end = r.end ? ENDS[r.end] || r.end : "still running at the last tick";
  box.appendChild(element("div", `Ended: ${end} after ${r.ticks} ticks. Goals ${r.goals_reached}/${r.goals.length}${r.success ? ", all reached" : ""}.`, r.success ? "end-success" : "end-short"));
  const goals = element("ul", "", "outcome-goals");
  for (const g of r.goals) goals.appendChild(element("li", `${g.holds ? "✓" : "✗"} ${g.goal}`, g.holds ? "holds" : "fails"));
  box.appendChild(goals);
  box.appendChild(termsTable([["score", r.score, r.breakdown]]));
  if (r.benchmark && r.benchmark.normalised !== undefined && r.benchmark.normalised !== null) {
    box.appendChild(element("div", `The task's own benchmark: ${r.benchmark.normalised.toFixed(1)} of 100`, "hint"));
  }
}

/// A table of score terms, one column per `[heading, score, breakdown]`.
export function termsTable(columns) {
  const table = element("table", "", "terms");
  const head = element("tr");
  head.appendChild(element("th", "term"));
  for (const [heading] of columns) head.appendChild(element("th", heading));
  table.appendChild(head);
  const terms = [...new Set(columns.flatMap(([, , b]) => Object.keys(b)))];
  const row = (name, values, className = "") => {
    const tr = element("tr", "", className);
    tr.appendChild(element("td", name));
    for (const v of values) tr.appendChild(element("td", v === undefined ? "-" : v.toFixed(2)));
    table.appendChild(tr);
  };
  for (const t of terms) row(t, columns.map(([, , b]) => b[t]));
  row("total", columns.map(([, s]) => s), "total");
  return table;
}

export async function showFrame(k) {
  const f = state.frames[k];
  if (!f) return;
  state.statuses = new Map(f.statuses.map((s) => [s.node, s.status]));
  state.running = f.running === undefined ? null : f.running;
  state.failures = new Map((f.failures || []).map((x) => [x.node, x.message]));
  $("tick").textContent = `${f.log ? "frame" : "tick"} ${f.tick}`;
  renderTree();
  // The running node stays in view as Play steps on.
  const running = document.querySelector("#tree .node.current, #tree .node.status-running");
  if (running) running.scrollIntoView({ block: "nearest" });
  if (f.log) {
    $("scene").innerHTML = "";
    $("frame-status").textContent = logFrameText(f);
    return;
  }
  const held = f.held ? `, holding ${f.held}` : "";
  const failed = (f.failures || []).map((x) => `; failed: ${x.action}: ${x.message}`).join("");
  $("frame-status").textContent = `tick ${f.tick}: ${f.running_action || "no action running"}${held}; root ${f.root || "-"}${failed}`;
  $("frame-status").classList.toggle("error", failed !== "");
  const r = await ask("picture", { tree: state.tree, tick: f.tick }, "simulate");
  if (r && Number($("slider").value) === k) $("scene").innerHTML = r.svg;
}

export function play() {
  if (state.playing) {
    clearInterval(state.playing);
    state.playing = null;
    $("play").textContent = "Play";
    return;
  }
  const slider = $("slider");
  if (Number(slider.value) >= Number(slider.max)) slider.value = 0;
  $("play").textContent = "Pause";
  state.playing = setInterval(() => {
    if (Number(slider.value) >= Number(slider.max)) return play();
    slider.value = Number(slider.value) + 1;
    showFrame(Number(slider.value));
  }, 150);
}

/// Forgets the episode on screen (the tree it ran is gone).
export function clearSimulation() {
  if (state.playing) play();
  state.frames = [];
  state.statuses = null;
  state.running = null;
  state.failures = new Map();
  state.log = null;
  $("slider").max = 0;
  $("slider").value = 0;
  $("tick").textContent = "tick -";
  $("scene").innerHTML = "";
  $("outcome").innerHTML = "";
  $("frame-status").textContent = "";
}

/// What belonged to the tree before an edit goes: its episode, completion offers and XML.
export function treeChanged() {
  clearSimulation();
  $("completions").innerHTML = "";
  $("xml-out").hidden = true;
  $("xml-out").value = "";
}
