//! What a scene must satisfy before it is simulated: every number finite and within a
//! physically sensible range, names unique and known, nothing overlapping at the start,
//! the skills and the goals in the node library. Errors name the field, its value and the
//! range.

use super::*;

impl Scene {
    fn bad(&self, message: String) -> SimError {
        SimError::Scene {
            scene: self.name.clone(),
            message,
        }
    }

    /// Every number of the scene within a physically sensible range (a bin of
    /// 3.4e38 m panicked inside parry3d, 1e9 substeps hung, a position of 1e300 scored
    /// minus infinity). The error names the field, its value and the range.
    fn check_ranges(&self) -> Result<(), SimError> {
        let range = |what: &str, x: f64, lo: f64, hi: f64| -> Result<(), SimError> {
            if x.is_finite() && (lo..=hi).contains(&x) {
                return Ok(());
            }
            Err(self.bad(format!(
                "{what} = {} is outside [{lo}, {hi}]",
                bt_core::text::short_number(x)
            )))
        };
        let positive = |what: &str, x: f64, hi: f64| -> Result<(), SimError> {
            if x.is_finite() && x > 0.0 && x <= hi {
                return Ok(());
            }
            Err(self.bad(format!(
                "{what} = {} is outside (0, {hi}]",
                bt_core::text::short_number(x)
            )))
        };
        let count = |what: &str, n: u64, hi: u64| -> Result<(), SimError> {
            if (1..=hi).contains(&n) {
                return Ok(());
            }
            Err(self.bad(format!("{what} = {n} is outside [1, {hi}]")))
        };
        const WORLD: f64 = 50.0; // metres from the origin, any axis
        const TURNS: f64 = 100.0; // radians
        count("tick_limit", self.tick_limit, 100_000)?;
        for (k, x) in self.base_start[..2].iter().enumerate() {
            range(&format!("base_start[{k}]"), *x, -WORLD, WORLD)?;
        }
        range("base_start[2] (yaw)", self.base_start[2], -TURNS, TURNS)?;
        for (k, x) in self.right.iter().chain(&self.front).enumerate() {
            range(&format!("right/front[{k}]"), *x, -1.0, 1.0)?;
        }
        let r = &self.robot;
        for (k, x) in r.footprint.iter().enumerate() {
            positive(&format!("robot.footprint[{k}]"), *x, 5.0)?;
        }
        positive("robot.base_speed", r.base_speed, 10.0)?;
        positive("robot.turn_speed", r.turn_speed, 20.0)?;
        positive("robot.tcp_speed", r.tcp_speed, 10.0)?;
        positive("robot.reach", r.reach, 5.0)?;
        range("robot.min_reach", r.min_reach, 0.0, r.reach)?;
        range("robot.shoulder_height", r.shoulder_height, 0.0, 5.0)?;
        for (k, x) in r.tuck.iter().enumerate() {
            range(&format!("robot.tuck[{k}]"), *x, -5.0, 5.0)?;
        }
        range("robot.approach_height", r.approach_height, 0.0, 2.0)?;
        range("robot.release_gap", r.release_gap, 0.0, 0.5)?;
        let b = &r.budgets;
        for (what, n) in [
            ("robot.budgets.grasp", b.grasp),
            ("robot.budgets.place", b.place),
            ("robot.budgets.place_in", b.place_in),
            ("robot.budgets.move_to", b.move_to),
        ] {
            count(what, u64::from(n), 10_000)?;
        }
        positive("timing.tick", self.timing.tick, 10.0)?;
        count("timing.substeps", u64::from(self.timing.substeps), 1000)?;
        count(
            "timing.solver_iterations",
            u64::from(self.timing.solver_iterations),
            100,
        )?;
        count("timing.calm_ticks", u64::from(self.timing.calm_ticks), 100)?;
        range("timing.settle_speed", self.timing.settle_speed, 0.0, 1.0)?;
        range(
            "timing.time_until_sleep",
            self.timing.time_until_sleep,
            0.0,
            100.0,
        )?;
        for (what, t) in [
            ("conditions", &self.conditions),
            ("score.tolerances", &self.score.tolerances),
        ] {
            for (field, x) in [
                ("pos", t.pos),
                ("angle", t.angle),
                ("robot_pos", t.robot_pos),
                ("robot_angle", t.robot_angle),
                ("near", t.near),
            ] {
                positive(&format!("{what}.{field}"), x, 10.0)?;
            }
        }
        // The weights: any finite number of a sensible size (the study's are at most 1000).
        if let Ok(serde_json::Value::Object(weights)) = serde_json::to_value(self.score.weights) {
            for (field, v) in weights {
                if let Some(x) = v.as_f64() {
                    range(&format!("score.weights.{field}"), x, -1e6, 1e6)?;
                }
            }
        }
        for o in &self.objects {
            for (k, x) in o.position.iter().enumerate() {
                range(
                    &format!("object {:?} position[{k}]", o.name),
                    *x,
                    -WORLD,
                    WORLD,
                )?;
            }
            range(&format!("object {:?} yaw", o.name), o.yaw, -TURNS, TURNS)?;
            for s in o.shape.sizes() {
                positive(&format!("object {:?} size", o.name), s, 20.0)?;
            }
        }
        Ok(())
    }

    /// Checks sizes, names, numbers, overlaps at start, the skills and the goals.
    pub fn check(&self) -> Result<(), SimError> {
        if self.version != SCENE_VERSION {
            return Err(self.bad(format!(
                "version {} is not supported (expected {SCENE_VERSION})",
                self.version
            )));
        }
        // Every number first: finite, positive where it must be, within its range.
        self.check_ranges()?;
        if let Some(best) = self.best_score
            && !best.is_finite()
        {
            return Err(self.bad(format!("best_score {best} is not a finite number")));
        }
        self.library().map_err(|e| self.bad(e.to_string()))?;
        for (i, o) in self.objects.iter().enumerate() {
            if o.name.trim().is_empty() || o.name.contains('"') {
                return Err(self.bad(format!("object {i} has an empty name or one with a '\"'")));
            }
            if self.objects[..i].iter().any(|p| p.name == o.name) {
                return Err(self.bad(format!("object {:?} is defined twice", o.name)));
            }
            if !is_colour(&o.colour) {
                return Err(self.bad(format!(
                    "object {:?} colour {:?} is not a colour: use #rgb, #rrggbb (with or without alpha) or a name of letters",
                    o.name,
                    bt_core::text::clip(&o.colour)
                )));
            }
            if o.container
                && !matches!(
                    o.shape,
                    Shape::OpenCylinder { .. } | Shape::OpenBox { .. } | Shape::Area { .. }
                )
            {
                return Err(self.bad(format!(
                    "object {:?} is marked container but its shape cannot hold anything",
                    o.name
                )));
            }
            if o.movable && (o.container || o.obstacle || o.shape.placed_by_base()) {
                return Err(self.bad(format!(
                    "object {:?} cannot be movable and a container, obstacle or area",
                    o.name
                )));
            }
        }
        // Movable objects may not start inside one another (resting contact is fine).
        let movable: Vec<&ObjectSpec> = self.objects.iter().filter(|o| o.movable).collect();
        for (i, a) in movable.iter().enumerate() {
            for b in &movable[i + 1..] {
                if boxes_overlap(a, b, 0.002) {
                    return Err(self.bad(format!(
                        "objects {:?} and {:?} overlap at the start",
                        a.name, b.name
                    )));
                }
            }
        }
        if let Some(sampling) = &self.sampling {
            sampling.check().map_err(|m| self.bad(m))?;
            // Every variation must exist, so a checked scene always has its samples.
            self.samples()?;
        }
        let lib = bt_core::NodeLibrary::study();
        for g in &self.goals {
            let tree = bt_core::format::import(
                g,
                &lib,
                bt_core::format::Format::StringForm,
                &bt_core::Origin::Text(format!("goal of {}", self.name)),
            )?
            .tree;
            for n in tree.root().preorder() {
                if let Some(leaf) = n.as_leaf() {
                    crate::binding::check_leaf(self, &lib, n.id(), leaf)?;
                }
            }
        }
        Ok(())
    }
}

/// Whether the axis-aligned boxes around two objects overlap by more than `slack`.
fn boxes_overlap(a: &ObjectSpec, b: &ObjectSpec, slack: f64) -> bool {
    let (ha, hb) = (a.shape.half_extents(), b.shape.half_extents());
    (0..3).all(|k| (a.position[k] - b.position[k]).abs() < ha[k] + hb[k] - slack)
}
