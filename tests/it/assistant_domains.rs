//! Sessions beyond the study's tasks and the offline methods: a robot of one's own (the
//! delivery cart of the `custom_robot` example, and one with a skill that panics), and a
//! language model on a local OpenAI-compatible server that answers well, answers garbage,
//! or hangs.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_assistant::{Domain, Event, Session, Settings, SimpleDomain, StudyTask};
use bt_core::goal_scorer::GoalScorer;
use bt_core::prelude::*;
use bt_core::symbolic::SymbolicWorld;
use bt_core::world_episode::WorldEpisode;
use bt_examples::delivery::{Cart, Rail, delivery, goal_tree};
use bt_llm::{OpenAiClient, OpenAiConfig};
use bt_tests::until_finished;
use std::thread;
use std::time::Duration;

fn cart_run(seed: u64) -> (Vec<Event>, String) {
    let domain = delivery(&Rail::default()).unwrap();
    let goals = goal_tree(&Rail::default()).unwrap();
    let settings = Settings {
        budget: Budget::default().evaluations(160),
        seed,
        ..Settings::default()
    };
    let s = Session::with_domain(domain, settings).unwrap();
    s.set_goals(&goals).unwrap();
    let events = until_finished(&s, None);
    let best = s.best().unwrap().tree;
    let score = s.simulate(&best).unwrap();
    assert!(score.reaches_goals(), "the best tree delivers both parcels");
    let text = export(&best, s.domain().library(), Format::StringForm);
    s.close();
    (events, text)
}

#[test]
fn a_robot_of_ones_own_gets_planned_and_optimised_trees() {
    let (events, best) = cart_run(1);
    let planned = events.iter().find_map(|e| match e {
        Event::Planned { text, .. } => Some(text.clone()),
        _ => None,
    });
    let planned = planned.expect("the planner ran on the cart's library");
    for leaf in [
        "go to \"shelf b\"",
        "pick \"blue box\"",
        "put \"red box\" on \"shelf a\"",
    ] {
        assert!(planned.contains(leaf), "{leaf} in {planned}");
    }
    let scores: Vec<f64> = events
        .iter()
        .filter_map(|e| match e {
            Event::Improved {
                score,
                success,
                method,
                ..
            } => {
                // The planned seed is reported first, as it is; GP's trees deliver.
                assert!(*success || method == "seed", "GP's trees deliver: {e:?}");
                Some(*score)
            }
            _ => None,
        })
        .collect();
    assert!(
        scores.len() >= 2,
        "GP improved on the planned tree: {scores:?}"
    );
    assert!(scores.windows(2).all(|w| w[1] > w[0]));
    assert_eq!(cart_run(1).1, best, "same seed, same tree");
}

/// A chat-completions server on 127.0.0.1 answering each request with the next reply
/// (content, delay); every wait is bounded.
fn serve(replies: Vec<(&'static str, Duration)>) -> (String, thread::JoinHandle<()>) {
    let server = tiny_http::Server::http("127.0.0.1:0").unwrap();
    let url = format!("http://{}/v1", server.server_addr().to_ip().unwrap());
    let handle = thread::spawn(move || {
        for (content, delay) in replies {
            let Ok(Some(mut req)) = server.recv_timeout(Duration::from_secs(20)) else {
                return;
            };
            let _ = std::io::Read::read_to_string(req.as_reader(), &mut String::new());
            thread::sleep(delay);
            let body = serde_json::json!({"choices": [{"message": {"role": "assistant", "content": content}}]});
            let json = "Content-Type: application/json"
                .parse::<tiny_http::Header>()
                .unwrap();
            let _ =
                req.respond(tiny_http::Response::from_string(body.to_string()).with_header(json));
        }
    });
    (url, handle)
}

/// A model's whole tree for the demo's goal (the tree writer's request comes second).
const DEMO_TREE: &str = "Reasoning: grasp the ball, then place it.\nTree:\ns( f( \"red ball\" in \"goal area\"? s( grasp \"red ball\"! place \"red ball\" in \"goal area\"! ) )";

fn translated_by(reply: &'static str, delay: Duration) -> (Vec<(String, String)>, String) {
    let (url, server) = serve(vec![(reply, delay), (DEMO_TREE, Duration::ZERO)]);
    let mut config = OpenAiConfig::new(&url, "test-model");
    config.timeout = Duration::from_millis(500);
    config.retries = 0;
    let s = Session::builder(StudyTask::load("demo").unwrap())
        .settings(Settings {
            budget: Budget::default().evaluations(32),
            ..Settings::default()
        })
        .language_model(OpenAiClient::new(config).unwrap())
        .start()
        .unwrap();
    s.set_goals_text("put the red ball in the goal area")
        .unwrap();
    let events = until_finished(&s, None);
    s.close();
    server.join().unwrap();
    // The translator's errors (the tree writer's request after it may time out too, when the
    // server is still sleeping over the first).
    let errors = events
        .iter()
        .filter_map(|e| match e {
            Event::Warning {
                source, message, ..
            } if source.starts_with("goal translator") => Some((source.clone(), message.clone())),
            _ => None,
        })
        .collect();
    let translator = events.iter().find_map(|e| match e {
        Event::GoalsTranslated {
            translator, goals, ..
        } => {
            assert_eq!(goals, &[r#""red ball" in "goal area"?"#.to_string()]);
            Some(translator.clone())
        }
        _ => None,
    });
    (errors, translator.expect("the goals were translated"))
}

#[test]
fn a_language_model_translates_and_a_failing_one_falls_back_offline() {
    let check = |reply, delay, want_translator: &str, want_error: Option<&str>| {
        let (errors, translator) = translated_by(reply, delay);
        assert_eq!(translator, want_translator, "{reply:?}: {errors:?}");
        match want_error {
            None => assert!(errors.is_empty(), "{errors:?}"),
            Some(needle) => assert!(
                errors.len() == 1
                    && errors[0].0 == "goal translator (llm)"
                    && errors[0].1.contains(needle),
                "{reply:?}: {errors:?}"
            ),
        }
    };
    let fast = Duration::ZERO;
    check(
        "Conditions:\n1. \"red ball\" in \"goal area\"?\n",
        fast,
        "llm",
        None,
    );
    check(
        "I would rather not.",
        fast,
        "offline",
        Some("no goal condition"),
    );
    check(
        "Conditions:\n1. \"red ball\" in \"goal area\"?\n",
        Duration::from_secs(2),
        "offline",
        Some("no answer within"),
    );
}

/// The cart with a skill that panics when driven faster than 0.95 m/tick: a custom skill
/// with a bug.
struct Reckless {
    cart: SimpleDomain<Cart>,
    sim: RecklessSim,
}

struct RecklessSim(RobotSimulator<Cart>);

impl Simulator for RecklessSim {
    type Episode = WorldEpisode<RobotWorld<Cart>>;
    fn start(&self, tree: &BehaviorTree) -> Result<Self::Episode, CoreError> {
        let too_fast = tree.root().preorder().iter().any(|n| {
            n.as_leaf().is_some_and(|l| {
                l.behavior == "go to"
                    && l.params
                        .get("speed")
                        .is_some_and(|v| v.numbers().first() > Some(&0.95))
            })
        });
        assert!(!too_fast, "the custom skill panics at full speed");
        self.0.start(tree)
    }
}

impl Domain for Reckless {
    type Simulator = RecklessSim;
    type Scorer = GoalScorer;
    type PlanningWorld = SymbolicWorld<RobotWorld<Cart>>;
    fn name(&self) -> &str {
        "reckless cart"
    }
    fn library(&self) -> &NodeLibrary {
        self.cart.library()
    }
    fn simulator(&self) -> &RecklessSim {
        &self.sim
    }
    fn scorer(&self, goals: Option<&BehaviorTree>) -> Self::Scorer {
        self.cart.scorer(goals)
    }
    fn planning_world(&self) -> Self::PlanningWorld {
        self.cart.planning_world()
    }
}

#[test]
fn a_panicking_custom_skill_is_an_error_event_and_the_session_goes_on() {
    let cart = delivery(&Rail::default()).unwrap();
    let sim = RecklessSim(cart.simulator().clone());
    let goals = goal_tree(&Rail::default()).unwrap();
    let settings = Settings {
        budget: Budget::default().evaluations(150),
        seed: 2,
        ..Settings::default()
    };
    let s = Session::with_domain(Reckless { cart, sim }, settings).unwrap();
    s.set_goals(&goals).unwrap();
    // GP: episodes that panic inside a batch score as failures; the run goes on.
    let gp = until_finished(&s, None);
    assert!(
        gp.iter()
            .any(|e| matches!(e, Event::Improved { success: true, .. }))
    );
    // BO samples speeds up to 1.0: the first panic stops BO with an error event, and
    // the run ends as failed.
    s.allow_structure_changes(false);
    let bo = until_finished(&s, None);
    assert!(
        bo.iter()
            .any(|e| matches!(e, Event::Error { source, message, .. }
            if source == "bo" && message.contains("panicked"))),
        "{bo:?}"
    );
    assert!(
        matches!(
            bo.last(),
            Some(Event::Finished {
                reason: StopReason::Failed,
                ..
            })
        ),
        "{bo:?}"
    );
    // The session carries on: a run on demand, and a new seed restarts GP.
    let best = s.best().unwrap();
    assert!(s.simulate(&best.tree).unwrap().reaches_goals());
    s.allow_structure_changes(true);
    assert!(matches!(
        until_finished(&s, None).last(),
        Some(Event::Finished { .. })
    ));
    s.close();
}

/// The cart whose planning world knows what the library does not (a parcel may be
/// wrapped): a world of one's own where `SimpleDomain`'s symbolic one is not enough.
struct WrappedCart {
    cart: SimpleDomain<Cart>,
    rail: Rail,
}

impl Domain for WrappedCart {
    type Simulator = RobotSimulator<Cart>;
    type Scorer = GoalScorer;
    type PlanningWorld = RobotWorld<Cart>;
    fn name(&self) -> &str {
        "wrapped cart"
    }
    fn library(&self) -> &NodeLibrary {
        self.cart.library()
    }
    fn simulator(&self) -> &Self::Simulator {
        self.cart.simulator()
    }
    fn scorer(&self, goals: Option<&BehaviorTree>) -> GoalScorer {
        self.cart.scorer(goals)
    }
    fn planning_world(&self) -> RobotWorld<Cart> {
        let mut cart = Cart::new(&self.rail);
        cart.instant = true;
        RobotWorld::new(cart)
    }
    fn held(&self, world: &RobotWorld<Cart>) -> Option<String> {
        world.robot().state.held.clone()
    }
    fn scene_info(&self) -> bt_core::goals::SceneInfo {
        self.cart.scene_info()
    }
}

fn wrapped_cart_session(url: &str) -> Vec<Event> {
    let rail = Rail {
        wrapped: vec!["blue box".into()],
        ..Rail::default()
    };
    let goals = goal_tree(&rail).unwrap();
    let cart = WrappedCart {
        cart: delivery(&rail).unwrap(),
        rail,
    };
    let mut config = OpenAiConfig::new(url, "test-model");
    config.timeout = Duration::from_millis(500);
    config.retries = 0;
    let s = Session::builder(cart)
        .settings(Settings {
            budget: Budget::default().evaluations(64),
            ..Settings::default()
        })
        .language_model(OpenAiClient::new(config).unwrap())
        .start()
        .unwrap();
    s.set_goals(&goals).unwrap();
    let events = until_finished(&s, None);
    s.close();
    events
}

#[test]
fn a_language_model_resolves_a_missing_precondition_inside_a_session() {
    // pick fails on the wrapped parcel; the library does not say why. The model names the
    // missing condition, the planner achieves it with unwrap.
    let (url, server) = serve(vec![(
        "Reasoning: the box must be unwrapped before it can be picked.\nConditions:\n1. unwrapped \"blue box\"?\n",
        Duration::ZERO,
    )]);
    let events = wrapped_cart_session(&url);
    server.join().unwrap();
    let rounds = events.iter().find_map(|e| match e {
        Event::Planned { rounds, text, .. } => Some((rounds.clone(), text.clone())),
        _ => None,
    });
    let (rounds, tree) = rounds.expect("planned");
    assert_eq!(rounds.len(), 1, "{rounds:?}");
    assert_eq!(rounds[0].failure, "Parcel is wrapped");
    assert_eq!(rounds[0].added, ["unwrapped \"blue box\"?"]);
    assert!(tree.contains("unwrap \"blue box\"!"), "{tree}");
    assert!(
        events
            .iter()
            .any(|e| matches!(e, Event::Improved { success: true, .. })),
        "the resolved plan delivers both parcels"
    );

    // The model is down: both resolvers fail with error events, the session still plans
    // what it can and optimises.
    let closed = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let url = format!("http://{}/v1", closed.local_addr().unwrap());
    drop(closed);
    let events = wrapped_cart_session(&url);
    let errors: Vec<&str> = events
        .iter()
        .filter_map(|e| match e {
            Event::Warning { source, .. } => Some(source.as_str()),
            _ => None,
        })
        .collect();
    assert!(errors.contains(&"resolver (llm)"), "{errors:?}");
    assert!(events.iter().any(|e| matches!(e, Event::Planned { .. })));
    assert!(matches!(events.last(), Some(Event::Finished { .. })));
}

/// On a robot of one's own the offline parser reads the library's condition templates; a
/// goal no template allows (a parcel on a parcel: `{parcel} on {shelf}` wants a shelf) is
/// refused at once with one error naming the clause and the conditions it was read
/// against, instead of error events from every method after it.
#[test]
fn goals_a_domain_cannot_express_are_one_clear_error() {
    let domain = delivery(&Rail::default()).unwrap();
    let s = Session::with_domain(domain, Settings::default()).unwrap();
    let e = s
        .set_goals_text("put the red box on the blue box")
        .unwrap_err()
        .to_string();
    assert!(e.contains("no condition of the library reads it"), "{e}");
    assert!(e.contains("(near, holding, on, unwrapped)"), "{e}");
    assert!(s.events().is_empty(), "no run started: {:?}", s.events());
    s.close();
}
