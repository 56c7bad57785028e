//! The `experiment` grid: tasks x variants x seeds as cells in one fixed order, a
//! deterministic share of them per shard (`--shard I/N`), each finished run one row of
//! `runs.csv`, and the rows of many shards merged into the table of one run. A shard's
//! directory also holds `grid.json`, what it was asked to run, so a merge refuses shards of
//! different grids and a resumed run refuses a changed one. Each run's best tree is kept
//! beside its row (`trees/`, [`Cell::tree_file`]), so a table's figures can be replayed.

use crate::cli::OutDir;
use anyhow::{Context, bail};
use bt_assistant::Variant;
use serde::{Deserialize, Serialize};
use statrs::statistics::Statistics;
use std::fmt::Write as _;
use std::path::Path;

/// One finished run: a row of `runs.csv`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// The task.
    pub task: String,
    /// The variant.
    pub variant: Variant,
    /// The seed.
    pub seed: u64,
    /// The best tree's normalised true score.
    pub normalised: f64,
    /// Its true score.
    pub true_score: f64,
    /// Whether it reaches every ground-truth goal.
    pub success: bool,
    /// Its size in nodes.
    pub size: usize,
    /// Episodes the run simulated.
    pub evaluations: u64,
    /// Wall-clock seconds (the one column that differs between identical runs).
    pub seconds: f64,
}

/// One cell of the grid.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub struct Cell {
    /// The task.
    pub task: String,
    /// The variant.
    pub variant: Variant,
    /// The seed.
    pub seed: u64,
}

/// What an experiment runs; written to `grid.json` beside its rows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Grid {
    /// Tasks, in table order.
    pub tasks: Vec<String>,
    /// Variants, in table order.
    pub variants: Vec<Variant>,
    /// Seeds 0 to `seeds - 1` per task and variant.
    pub seeds: u64,
    /// Wall-clock budget of each run (phase), seconds.
    pub seconds: Option<f64>,
    /// Evaluation budget of each run (phase).
    pub evaluations: Option<u64>,
    /// A second phase of the same budget with structure changes off.
    pub then_parameters: bool,
    /// The methods' parameters every run starts from (`experiment --config`); the grid
    /// sets each run's variant, seed, budget and threads.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub config: Option<bt_assistant::Config>,
}

/// A shard's job, written to `grid.json` in its directory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Job {
    /// The whole grid.
    pub grid: Grid,
    /// The share of it this directory runs.
    pub shard: Shard,
}

/// `I/N`: shard I (0-based) of N.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// This shard.
    pub index: usize,
    /// Shards in all.
    pub count: usize,
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("{s:?} is not I/N with 0 <= I < N (e.g. 0/4)");
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count) = (
            i.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

impl Grid {
    /// Every cell, task by task, variant by variant, seed by seed.
    pub fn cells(&self) -> Vec<Cell> {
        let mut out = Vec::new();
        for task in &self.tasks {
            for &variant in &self.variants {
                for seed in 0..self.seeds {
                    out.push(Cell {
                        task: task.clone(),
                        variant,
                        seed,
                    });
                }
            }
        }
        out
    }

    /// Shard `shard`'s cells: every N-th from the I-th, so shards of a grid ordered by task
    /// get a share of every task.
    pub fn shard(&self, shard: Shard) -> Vec<Cell> {
        let cells = self.cells().into_iter().enumerate();
        cells
            .filter(|(i, _)| i % shard.count == shard.index)
            .map(|(_, c)| c)
            .collect()
    }

    /// The budget of each run, as the table's caption says it.
    pub fn budget_text(&self) -> String {
        let one = match (self.seconds, self.evaluations) {
            (Some(s), Some(n)) => format!("{s} s or {n} evaluations"),
            (Some(s), None) => format!("{s} s"),
            (None, Some(n)) => format!("{n} evaluations"),
            (None, None) => "no budget".into(),
        };
        match self.then_parameters {
            true => format!("{one} with structure changes, then {one} without"),
            false => one,
        }
    }
}

impl Job {
    /// Writes `grid.json` into `out`, or, when one is there (a resumed run), checks that it
    /// is this job. A directory with rows or a table but no `grid.json` (a grid from before
    /// grids were written down) is refused: its rows would be taken for this grid's.
    pub fn claim(&self, out: &OutDir) -> anyhow::Result<()> {
        let path = out.path().join("grid.json");
        if path.exists() {
            let there = Job::read(out.path())?;
            if &there != self {
                bail!(
                    "{}: written for another grid or shard ({there:?}); give a new --out",
                    path.display()
                );
            }
            return Ok(());
        }
        let earlier = ["runs.csv", "table.md"].map(|f| out.path().join(f));
        if let Some(file) = earlier.iter().find(|f| f.exists()) {
            bail!(
                "{}: the results of a grid that has no grid.json; give a new --out",
                file.display()
            );
        }
        out.write("grid.json", serde_json::to_string_pretty(self)?)
    }

    /// The job of the experiment directory `dir`.
    pub fn read(dir: &Path) -> anyhow::Result<Job> {
        let path = dir.join("grid.json");
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        serde_json::from_str(&text).with_context(|| format!("{}: not a grid", path.display()))
    }

    /// The cells of this shard.
    pub fn cells(&self) -> Vec<Cell> {
        self.grid.shard(self.shard)
    }
}

impl Row {
    /// The cell this row is the run of.
    pub fn cell(&self) -> Cell {
        Cell {
            task: self.task.clone(),
            variant: self.variant,
            seed: self.seed,
        }
    }
}

impl Cell {
    /// Where, inside a run's directory, the best tree of this cell is written (string
    /// form): `trees/<task>.<variant>.<seed>.bt`.
    pub fn tree_file(&self) -> String {
        format!("trees/{}.{}.{}.bt", self.task, self.variant, self.seed)
    }
}

/// The rows of `dir/runs.csv` (none when there is no such file); a row that does not parse
/// is an error naming its line.
pub fn read_rows(dir: &Path) -> anyhow::Result<Vec<Row>> {
    let path = dir.join("runs.csv");
    if !path.exists() {
        return Ok(Vec::new());
    }
    let mut reader =
        csv::Reader::from_path(&path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut rows = Vec::new();
    for (i, row) in reader.deserialize().enumerate() {
        rows.push(row.with_context(|| format!("{} line {}", path.display(), i + 2))?);
    }
    Ok(rows)
}

/// `rows` as CSV with a header.
pub fn rows_csv(rows: &[Row]) -> anyhow::Result<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r)?;
    }
    if rows.is_empty() {
        return Ok(
            "task,variant,seed,normalised,true_score,success,size,evaluations,seconds\n".into(),
        );
    }
    Ok(String::from_utf8(w.into_inner()?)?)
}

/// The rows of the shard directories `dirs`, one per cell, in grid order. Every directory
/// must hold the same grid; a cell run twice must have the same result (its seconds aside).
/// With each row, the directory it came from (where its tree is).
pub fn merge(dirs: &[std::path::PathBuf]) -> anyhow::Result<(Grid, Vec<(Row, &Path)>)> {
    let Some(first) = dirs.first() else {
        bail!("--merge needs at least one directory");
    };
    let grid = Job::read(first)?.grid;
    let mut by_cell: std::collections::BTreeMap<Cell, (Row, &Path)> = Default::default();
    for dir in dirs {
        let g = Job::read(dir)?.grid;
        if g != grid {
            bail!(
                "{} and {} hold different grids: {grid:?} and {g:?}",
                first.display(),
                dir.display()
            );
        }
        for row in read_rows(dir)? {
            if let Some((old, from)) = by_cell.get(&row.cell()) {
                let same = Row {
                    seconds: old.seconds,
                    ..row.clone()
                };
                if &same != old {
                    bail!(
                        "{} {} seed {} differs between {} and {}",
                        row.task,
                        row.variant,
                        row.seed,
                        from.display(),
                        dir.display()
                    );
                }
                continue;
            }
            by_cell.insert(row.cell(), (row, dir));
        }
    }
    let rows = grid
        .cells()
        .iter()
        .filter_map(|c| by_cell.get(c).map(|(r, dir)| (r.clone(), *dir)))
        .collect();
    Ok((grid, rows))
}

/// The two-sided p-value of a Mann-Whitney U test (statrs) that `a` and `b` come from one
/// distribution, over their finite values; none when either has none or the test has no
/// answer (every value tied).
pub fn rank_test(a: &[f64], b: &[f64]) -> Option<f64> {
    use statrs::stats_tests::Alternative;
    use statrs::stats_tests::mannwhitneyu::{MannWhitneyUMethod, mannwhitneyu};
    let finite =
        |xs: &[f64]| -> Vec<f64> { xs.iter().copied().filter(|x| x.is_finite()).collect() };
    let (a, b) = (finite(a), finite(b));
    // The normal approximation with continuity correction (scipy's "asymptotic"): statrs
    // 0.19.1's exact method returns p = 1 for two fully separated samples of 5 (scipy: 2/252).
    let method = MannWhitneyUMethod::AsymptoticInclContinuityCorrection;
    let (_, p) = mannwhitneyu(&a, &b, method, Alternative::TwoSided).ok()?;
    p.is_finite().then_some(p)
}

/// The Markdown table: normalised true score, mean (sample sd) per variant and task, with
/// the count of runs where a cell lacks some, and for every variant after the first the p
/// of a rank test against the first (usually FULL) on the same task.
pub fn table(grid: &Grid, rows: &[Row], command: &str) -> String {
    let mut md = format!(
        "Normalised true score, mean (sd) over {} seeds, {} per run{}, `{command}`\n\n| variant |",
        grid.seeds,
        grid.budget_text(),
        match grid
            .config
            .as_ref()
            .is_some_and(|c| *c != bt_assistant::Config::default())
        {
            true => " with the methods' parameters of grid.json's `config`",
            false => "",
        }
    );
    for t in &grid.tasks {
        let _ = write!(md, " {t} |");
    }
    md.push_str("\n|---|");
    md.push_str(&"---|".repeat(grid.tasks.len()));
    md.push('\n');
    let runs = |t: &String, v| -> Vec<f64> {
        rows.iter()
            .filter(|r| &r.task == t && r.variant == v)
            .map(|r| r.normalised)
            .collect()
    };
    for (i, &v) in grid.variants.iter().enumerate() {
        let _ = write!(md, "| {v} |");
        for t in &grid.tasks {
            let xs = runs(t, v);
            let mean = if xs.is_empty() {
                f64::NAN
            } else {
                xs.iter().mean()
            };
            // Sample standard deviation; one run has none (0).
            let sd = if xs.len() < 2 {
                0.0
            } else {
                xs.iter().std_dev()
            };
            let _ = write!(md, " {mean:.1} ({sd:.1})");
            if (xs.len() as u64) < grid.seeds {
                let _ = write!(md, " [{} of {} runs]", xs.len(), grid.seeds);
            }
            if i > 0
                && let Some(p) = rank_test(&xs, &runs(t, grid.variants[0]))
            {
                let _ = write!(md, " p {p:.2}");
            }
            md.push_str(" |");
        }
        md.push('\n');
    }
    if let Some(first) = grid.variants.first()
        && grid.variants.len() > 1
    {
        let _ = write!(
            md,
            "\np: two-sided Mann-Whitney U test (statrs, normal approximation) of the variant's runs against {first}'s on the same task.\n"
        );
    }
    md
}

#[cfg(test)]
mod tests {
    use super::{Grid, Job, Shard, rank_test};
    use crate::cli::OutDir;

    #[test]
    fn a_directory_of_other_results_is_refused() {
        let job = |seeds| Job {
            grid: Grid {
                tasks: vec!["cubes_and_bowl".into()],
                variants: vec![bt_assistant::Variant::Full],
                seeds,
                seconds: None,
                evaluations: Some(10),
                then_parameters: false,
                config: None,
            },
            shard: Shard { index: 0, count: 1 },
        };
        let dir = tempfile::tempdir().expect("a directory");
        let out = OutDir::prepare(dir.path()).expect("writable");
        job(1).claim(&out).expect("an empty directory");
        job(1)
            .claim(&out)
            .expect("its own grid again (a resumed run)");
        let other = job(2).claim(&out).expect_err("another grid");
        assert!(other.to_string().contains("another grid"), "{other}");
        // Rows of a grid from before grid.json, without it: refused by name.
        std::fs::remove_file(dir.path().join("grid.json")).expect("removed");
        std::fs::write(dir.path().join("runs.csv"), "task\n").expect("written");
        let old = job(1).claim(&out).expect_err("rows without a grid");
        assert!(
            old.to_string().contains("runs.csv") && old.to_string().contains("no grid.json"),
            "{old}"
        );
    }

    #[test]
    fn rank_test_separates_what_differs() {
        let low = [1.0, 2.0, 3.0, 4.0, 5.0];
        let high = [6.0, 7.0, 8.0, 9.0, 10.0];
        // scipy.stats.mannwhitneyu(low, high, method="asymptotic"): p = 0.012186.
        let p = rank_test(&low, &high).expect("a p");
        assert!((p - 0.012186).abs() < 1e-5, "{p}");
        let mixed = [1.5, 3.5, 5.5, 7.5, 9.5];
        assert!(rank_test(&mixed, &[1.0, 4.0, 5.0, 8.0, 10.0]).expect("a p") > 0.5);
        assert_eq!(rank_test(&[], &high), None);
        assert_eq!(rank_test(&[f64::NAN], &high), None, "NaN runs do not count");
    }
}
