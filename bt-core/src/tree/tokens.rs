//! The string form's opening tokens of the controls and decorators (`s(`, `repeat:3(`),
//! also their labels in messages and pictures.

use super::{Control, Decorator};

impl Control {
    /// The node's opening token in the study's string form, e.g. `s(` or `p:2:1(`; also
    /// its label in messages and pictures (without the parenthesis).
    pub fn token(&self) -> String {
        match self {
            Control::Sequence => "s(".into(),
            Control::Fallback => "f(".into(),
            Control::SequenceWithMemory => "sm(".into(),
            Control::FallbackWithMemory => "fm(".into(),
            Control::SequenceStar => "ss(".into(),
            Control::Parallel {
                success_threshold: -1,
                failure_threshold: 1,
            } => "p(".into(),
            Control::Parallel {
                success_threshold,
                failure_threshold,
            } => format!("p:{success_threshold}:{failure_threshold}("),
            Control::IfThenElse => "if_then_else(".into(),
            Control::WhileDoElse => "while_do_else(".into(),
            Control::ParallelAll { max_failures: 1 } => "parallel_all(".into(),
            Control::ParallelAll { max_failures } => format!("parallel_all:{max_failures}("),
        }
    }
}

impl Decorator {
    /// The node's opening token in the study's string form, e.g. `repeat:3(`.
    pub fn token(&self) -> String {
        match self {
            Decorator::Inverter => "inverter(".into(),
            Decorator::ForceSuccess => "force_success(".into(),
            Decorator::ForceFailure => "force_failure(".into(),
            Decorator::Repeat { cycles } => format!("repeat:{cycles}("),
            Decorator::RetryUntilSuccessful { attempts } => format!("retry:{attempts}("),
            Decorator::Timeout { ticks } => format!("timeout:{ticks}("),
            Decorator::KeepRunningUntilFailure => "keep_running_until_failure(".into(),
            Decorator::RunOnce { then_skip: true } => "run_once(".into(),
            Decorator::RunOnce { then_skip: false } => "run_once:keep(".into(),
        }
    }
}
