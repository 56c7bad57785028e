// The session on screen: starting one for the chosen task (or asking first when work would
// be replaced), the goals typed and understood, the palette and the skills the AI may use.

import { $, state, note, element } from "./state.js";
import { ask } from "./protocol.js";
import { renderTree, nodes, add } from "./tree.js";
import { saveState } from "./store.js";
import { clearSimulation } from "./outcome.js";
import { clearSuggestions, runStarted } from "./suggestions.js";
import { recordAction, recordStart } from "./record.js";

/// Opens a session on the chosen task; the tree, suggestions and simulation start afresh.
export async function start() {
  const task = $("task").value;
  const r = await ask("start", { task, variant: $("variant").value, seconds: 30 });
  if (!r) {
    // The old session goes on: the chooser shows its task again.
    if (state.sessionTask) $("task").value = state.sessionTask;
    return false;
  }
  // Goals typed for another task do not carry over to this one.
  if (state.sessionTask && state.sessionTask !== task) $("goals-text").value = "";
  state.sessionTask = task;
  state.library = r.session.library.behaviors;
  state.objects = r.session.objects.objects;
  state.tree = { version: 1, root: { id: 0, control: "sequence", children: [] } };
  state.selected = 0;
  state.selection = new Set([0]);
  state.undo = [];
  state.redo = [];
  state.started = Date.now();
  state.allowStructure = r.session.config.settings.allow_structure;
  $("structure").checked = state.allowStructure;
  clearSuggestions();
  clearSimulation();
  showGoals([], []);
  $("preview").innerHTML = "";
  $("feedback-out").innerHTML = "";
  $("task-change").hidden = true;
  describeScene(r.session.objects);
  renderPalette();
  renderTree();
  $("model").textContent = r.session.language_model
    ? "language model: on"
    : "language model: off (offline methods)";
  state.goalsSet = false;
  recordStart(task, $("variant").value);
  note(`start: a session on ${task} (${r.session.domain})`);
  saveState();
  return true;
}

/// The scene's own words, and a goals placeholder made of its objects.
function describeScene(scene) {
  $("scene-description").textContent = scene.description;
  const movable = scene.objects.filter((o) => o.movable).map((o) => o.name);
  const container = scene.objects.find((o) => o.container);
  const first = movable[0] || "object";
  const example = container && container.name !== first
    ? `put the ${first} in the ${container.name}`
    : `put the ${first} on the ${movable[1] || "floor"}`;
  $("goals-text").placeholder = `${example}, …`;
}

/// The task chooser changed: an empty tree starts the new session at once; work on screen
/// is not replaced before the user says so.
export function taskChosen() {
  const task = $("task").value;
  if (!state.sessionTask || task === state.sessionTask) return;
  const work = state.tree ? nodes(state.tree.root).length > 1 : false;
  if (!work) {
    start();
    return;
  }
  $("task-change-text").textContent = `Start a new session on ${task}? The tree of ${state.sessionTask} on screen is replaced (download it first to keep it).`;
  $("task-change").hidden = false;
}

export function keepTask() {
  $("task").value = state.sessionTask;
  $("task-change").hidden = true;
}

export async function setGoals() {
  const r = await ask("goals_text", { text: $("goals-text").value }, "goals");
  if (!r) return;
  state.goalsSet = true;
  saveState();
  recordAction("goals", $("goals-text").value);
  runStarted(r.run, "new goals");
  showGoals(r.goals.map((text) => ({ text })), r.unparsed, r.ambiguous || []);
  $("run-status").textContent = `run ${r.run}: planning`;
  const p = await ask("preview");
  if (p && p.svg) $("preview").innerHTML = p.svg;
}

/// The goals as the session holds them: each one's text and, once a tree ran on them,
/// whether it holds (`holds`).
export function showGoals(goals, unparsed, ambiguous = []) {
  const ul = $("goals-understood");
  ul.innerHTML = "";
  for (const g of goals) {
    const mark = g.holds === undefined ? "" : g.holds ? "✓ " : "✗ ";
    const li = element("li", mark + g.text, g.holds === undefined ? "" : g.holds ? "holds" : "fails");
    ul.appendChild(li);
  }
  const bad = $("goals-unparsed");
  bad.innerHTML = "";
  for (const u of unparsed) bad.appendChild(element("li", `not understood: "${u.line}" (${u.reason})`));
  for (const a of ambiguous) {
    bad.appendChild(element("li", `ambiguous: "${a.line}" read as ${a.chosen}, not ${a.alternatives.join(" or ")}`, "ambiguous"));
  }
}

/// The goals list follows the session: a run's seed reports the goals in force (feedback
/// may have reordered or moved them) and which of them it reaches.
export function goalsOfRun(goals) {
  const unparsed = [...$("goals-unparsed").children].map((li) => li.cloneNode(true));
  showGoals(goals.map((g) => ({ text: g.goal, holds: g.holds })), []);
  for (const li of unparsed) $("goals-unparsed").appendChild(li);
}

// ---- palette and skills ---------------------------------------------------------------

export function renderPalette() {
  const ul = $("palette");
  ul.innerHTML = "";
  const items = [
    { control: "sequence", name: "Sequence →" },
    { control: "fallback", name: "Fallback ?" },
    ...state.library.map((b) => ({ behavior: b.name, name: `${b.name}${b.kind === "condition" ? "?" : "!"}`, title: b.description })),
  ];
  for (const item of items) {
    const li = document.createElement("li");
    if (item.behavior) {
      const c = document.createElement("input");
      c.type = "checkbox";
      c.checked = true;
      c.className = "skill";
      c.value = item.behavior;
      c.title = "the AI may use this";
      c.onchange = setSkills;
      li.appendChild(c);
    }
    // A button: Tab reaches it, Enter adds it; dragged, it drops where the canvas shows.
    const a = element("button", item.name, "add");
    a.title = `${item.title || ""} (click or Enter: add to the chosen node; drag onto the canvas)`.trim();
    a.dataset.add = item.behavior || item.control;
    a.draggable = true;
    a.ondragstart = (e) => {
      const { behavior, control } = item;
      e.dataTransfer.setData("application/x-betr-palette", JSON.stringify({ behavior, control }));
      e.dataTransfer.effectAllowed = "copy";
    };
    a.onclick = () => add(item);
    li.appendChild(a);
    ul.appendChild(li);
  }
}

async function setSkills() {
  const enabled = [...document.querySelectorAll("#palette .skill")].filter((c) => c.checked).map((c) => c.value);
  const r = await ask("skills", { enabled });
  if (r) note(`skills: the AI uses ${r.enabled.join(", ")}`);
}
