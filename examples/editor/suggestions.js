// The assistant's suggestions, grouped by the run that found them (a header naming what
// started it), at most the best few per run, the session's best marked. Choosing one shows
// what it changes against the tree on screen (added, removed, changed parameters, marked
// on its outline) and its score terms beside the screen tree's, before anything loads.

import { $, state, element } from "./state.js";
import { ask } from "./protocol.js";
import { label, load, nodes } from "./tree.js";
import { diffTrees } from "./diff.js";
import { termsTable } from "./outcome.js";
import { renderCanvas } from "./canvas.js";

/// Rows kept per run: each improvement beats the last, so the newest few are its best.
export const KEPT_PER_RUN = 3;

const runs = new Map(); // run id -> { body, header, rows }

/// A run the page started: its group says what started it.
export function runStarted(run, what) {
  const g = group(run);
  g.what = what;
  g.header.firstChild.textContent = `run ${run}: ${what}`;
}

/// The run ended: its header says how.
export function runFinished(e) {
  const g = runs.get(e.run);
  if (g) g.header.firstChild.textContent = `run ${e.run}: ${g.what} (finished: ${e.reason}, ${e.evaluations} evaluations)`;
}

function group(run) {
  if (runs.has(run)) return runs.get(run);
  const body = element("tbody", "", "run");
  body.dataset.run = run;
  const header = element("tr", "", "run-header");
  const th = element("th", `run ${run}`);
  th.colSpan = 5;
  header.appendChild(th);
  body.appendChild(header);
  $("suggestions").querySelector("thead").after(body);
  const g = { body, header, rows: [], what: "" };
  runs.set(run, g);
  return g;
}

export function clearSuggestions() {
  for (const g of runs.values()) g.body.remove();
  runs.clear();
  closePreview();
}

/// An `improved` event: a row in its run's group, marked as the session's best.
export function addSuggestion(e) {
  const g = group(e.run);
  const row = element("tr", "", e.success ? "reaches" : "");
  // Goals and the green row are the user's goals; the study's 0-100 figure is the task's benchmark.
  const normalised = e.benchmark ? e.benchmark.normalised : null;
  const norm = normalised === null || normalised === undefined ? "-" : normalised.toFixed(1);
  const goals = `${e.goals_reached}/${(e.goals || []).length}`;
  for (const v of [e.score.toFixed(2), norm, e.size, goals, e.method]) row.appendChild(element("td", String(v)));
  row.title = `${e.text}\n(choose to see what it changes)`;
  row.onclick = () => preview(e, row);
  for (const old of document.querySelectorAll("#suggestions tr.best")) old.classList.remove("best");
  row.classList.add("best");
  g.header.after(row);
  g.rows.unshift(row);
  while (g.rows.length > KEPT_PER_RUN) g.rows.pop().remove();
  $("run-status").textContent = `run ${e.run}: best ${e.score.toFixed(2)} (${e.method})`;
}

// ---- the preview ----------------------------------------------------------------------

let previewing = null; // the event previewed

/// Shows what suggestion `e` changes and why it scores better; Load puts it on screen.
export async function preview(e, row) {
  previewing = e;
  for (const r of document.querySelectorAll("#suggestions tr.previewed")) r.classList.remove("previewed");
  row.classList.add("previewed");
  const box = $("suggestion-preview");
  box.hidden = false;
  box.innerHTML = "";
  box.appendChild(element("h3", `run ${e.run}, ${e.method}: score ${e.score.toFixed(2)}, goals ${e.goals_reached}/${(e.goals || []).length}`));
  const d = state.tree ? diffTrees(state.tree, e.tree, label) : { marks: new Map(), added: [], removed: [], changed: [] };
  const summary = element("ul", "", "diff-summary");
  for (const [what, list, className] of [["added", d.added, "diff-added"], ["removed", d.removed, "diff-removed"], ["changed", d.changed, "diff-changed"]]) {
    for (const x of list) summary.appendChild(element("li", `${what}: ${x}`, className));
  }
  if (!summary.children.length) summary.appendChild(element("li", "the same tree as on screen"));
  box.appendChild(summary);
  // Why it is better: both trees' terms, side by side (filled in below).
  const terms = element("div", "comparing the score terms…", "hint");
  terms.id = "preview-terms";
  box.appendChild(terms);
  const buttons = element("div", "", "toolbar");
  const loadIt = element("button", "Load it", "primary");
  loadIt.id = "preview-load";
  loadIt.onclick = () => {
    load(e.tree, `load suggestion of run ${e.run} (${e.method})`);
    closePreview();
  };
  const close = element("button", "Close");
  close.id = "preview-close";
  close.onclick = closePreview;
  $("banner-load").onclick = loadIt.onclick;
  $("banner-close").onclick = closePreview;
  buttons.append(loadIt, close);
  box.appendChild(buttons);
  box.appendChild(outline(e.tree.root, d.marks));
  // The canvas shows the suggestion with the same marks until Load or Close.
  state.preview = { tree: e.tree, marks: d.marks };
  renderCanvas();
  const screen = state.tree;
  const [mine, theirs] = await Promise.all([
    screen && nodes(screen.root).length > 1 ? ask("simulate", { tree: screen }, "compare") : null,
    ask("simulate", { tree: e.tree }, "compare"),
  ]);
  if (previewing !== e || !theirs) return;
  const columns = mine ? [["on screen", mine.score, mine.breakdown]] : [];
  columns.push(["suggestion", theirs.score, theirs.breakdown]);
  terms.className = "";
  terms.textContent = "";
  terms.appendChild(termsTable(columns));
}

export function closePreview() {
  previewing = null;
  if (state.preview) {
    state.preview = null;
    renderCanvas();
  }
  $("suggestion-preview").hidden = true;
  $("suggestion-preview").innerHTML = "";
  for (const r of document.querySelectorAll("#suggestions tr.previewed")) r.classList.remove("previewed");
}

/// A read-only outline of `n` with the diff's classes.
function outline(n, marks) {
  const box = element("div", "", "preview-node");
  const row = element("div", label(n), `node ${marks.get(n.id) || ""}`);
  if (n.locked) row.classList.add("locked");
  box.appendChild(row);
  if ((n.children || []).length) {
    const kids = element("div", "", "children");
    for (const c of n.children) kids.appendChild(outline(c, marks));
    box.appendChild(kids);
  }
  return box;
}
