//! The benchmark scene sets: splits disjoint, deterministic and matched in difficulty; the episode
//! rule holds for every generated episode; no evaluation episode is drawn by a training stream.

use avsim::nav::{NavConfig, NavGraph};
use avsim::scene::Scene;
use avsim::split::Split;
use avsim::task::assets::parse_scene_name;
use avsim::task::benchmark::statistics::statistics;
use avsim::task::benchmark::{fixed_episodes, Benchmark, TEST_EPISODE_COUNT};
use avsim::task::episode::rule;
use avsim::task::{EnvConfig, Episode, Sensor, World};
use std::collections::{HashMap, HashSet};

fn nav_of(scene: &str) -> NavGraph {
    let (preset, seed) = parse_scene_name(scene).unwrap();
    NavGraph::build(&Scene::procedural(seed, preset).unwrap(), &NavConfig::for_preset(preset)).unwrap()
}

/// Every deterministic part of the rule, and the ratio rejection's effect: among straight episodes
/// (ratio < 1.1) at most the share habitat-lab's keep probability allows at its largest.
fn assert_rule_holds(episodes: &[Episode]) {
    let mut navs: HashMap<String, NavGraph> = HashMap::new();
    let mut straight = 0;
    for e in episodes {
        let nav = navs.entry(e.scene.clone()).or_insert_with(|| nav_of(&e.scene));
        let d = nav.geodesic_distance(e.start_node, e.goal_node).unwrap();
        assert_eq!(d, e.geodesic_distance_m, "{e:?}");
        assert!((rule::MIN_GEODESIC_M..=rule::MAX_GEODESIC_M).contains(&d), "{e:?}");
        let (s, g) = (nav.position(e.start_node).unwrap(), nav.position(e.goal_node).unwrap());
        assert!((s.y - g.y).abs() <= rule::MAX_FLOOR_GAP_M, "{e:?}");
        let euclidean = ((s.x - g.x).powi(2) + (s.y - g.y).powi(2) + (s.z - g.z).powi(2)).sqrt();
        if d / euclidean < rule::MIN_DISTANCE_RATIO {
            straight += 1;
        }
        assert!(e.oracle_action_count as f32 >= d / nav.spacing_m() + 1.0, "{e:?}");
    }
    let share = straight as f64 / episodes.len() as f64;
    assert!(share < 0.3, "{straight} of {} episodes are straight", episodes.len());
}

#[test]
fn replica_splits_are_disjoint_deterministic_and_shaped_like_soundspaces() {
    let homes = Benchmark::Replica.homes().unwrap();
    let names: Vec<Vec<String>> = Split::ALL.iter().map(|&s| homes.names(s)).collect();
    assert_eq!(names.iter().map(Vec::len).collect::<Vec<_>>(), vec![9, 4, 5]);
    let all: HashSet<&String> = names.iter().flatten().collect();
    assert_eq!(all.len(), 18, "a home in two splits: {names:?}");
    for home in Split::ALL.iter().flat_map(|&s| homes.split(s)) {
        assert!(home.floor_area_m2 >= Benchmark::Replica.min_floor_area_m2(), "{home:?}");
    }
    // Pinned: the benchmark is fixed. A change of the generator that moves it must say so here.
    assert_eq!(
        names[2],
        ["replica-10000033", "replica-10000039", "replica-10000068", "replica-10000107", "replica-10000120"]
    );
}

#[test]
fn replica_val_and_test_are_as_long_as_train() {
    let stats = statistics(Benchmark::Replica).unwrap();
    let train = stats[0].geodesic_m.mean;
    for s in &stats[1..] {
        let gap = (s.geodesic_m.mean - train).abs() / train;
        assert!(gap < 0.10, "{:?} mean geodesic {} vs train {train}", s.split, s.geodesic_m.mean);
        assert_eq!(s.episodes, TEST_EPISODE_COUNT);
    }
}

#[test]
fn fixed_episodes_follow_the_rule_and_are_deterministic() {
    let sounds = vec!["telephone".to_string()];
    let test = fixed_episodes(Benchmark::Replica, Split::Test, &sounds).unwrap();
    assert_eq!(test.len(), TEST_EPISODE_COUNT);
    assert_eq!(test, fixed_episodes(Benchmark::Replica, Split::Test, &sounds).unwrap());
    assert_rule_holds(&test);
    let scenes: HashSet<&str> = test.iter().map(|e| e.scene.as_str()).collect();
    assert_eq!(scenes.len(), 5, "every test home hosts episodes");
    // The sound list draws each episode's sound and nothing else: settings pair episode by episode.
    let bank = vec!["a".to_string(), "b".to_string()];
    let multiple = fixed_episodes(Benchmark::Replica, Split::Test, &bank).unwrap();
    assert!(multiple.iter().any(|e| e.sound == "a") && multiple.iter().any(|e| e.sound == "b"));
    let geometry = |e: &Episode| (e.scene.clone(), e.start_node, e.start_heading, e.goal_node);
    assert!(test.iter().zip(&multiple).all(|(h, m)| geometry(h) == geometry(m)));
}

fn benchmark_world(split: Split) -> World {
    World::new(EnvConfig {
        benchmark: Some(Benchmark::Replica),
        split,
        sensors: vec![Sensor::Depth],
        ..EnvConfig::default()
    })
    .unwrap()
}

#[test]
fn no_evaluation_episode_is_a_training_episode_and_training_follows_the_rule() {
    let train = benchmark_world(Split::Train);
    let key = |e: &Episode| (e.scene.clone(), e.start_node, e.goal_node, e.start_heading, e.sound.clone());
    let mut evaluation = HashSet::new();
    for split in [Split::Val, Split::Test] {
        let world = benchmark_world(split);
        let episodes = world.replayed_episodes().unwrap();
        assert_eq!(episodes.len(), TEST_EPISODE_COUNT);
        evaluation.extend(episodes.iter().map(key));
    }
    // The first 10^5 training episodes: 16 env streams of 6,250 each.
    let mut drawn = Vec::new();
    for i in 0..16u64 {
        let mut env = avsim::task::Env::new(&train, i, 16, i).unwrap();
        for _ in 0..6_250 {
            env.reset(&train).unwrap();
            drawn.push(env.episode().unwrap().clone());
        }
    }
    assert_eq!(drawn.len(), 100_000);
    assert!(drawn.iter().all(|e| !evaluation.contains(&key(e))));
    let train_homes: HashSet<String> = train.scene_names().iter().cloned().collect();
    assert!(drawn.iter().all(|e| train_homes.contains(&e.scene)));
    assert_rule_holds(&drawn[..2_000]);
}

#[test]
fn benchmarks_refuse_settings_that_bring_their_own_scenes() {
    let e = EnvConfig::from_json(r#"{"benchmark": "replica", "preset": "soundspaces-replica", "data_root": "/x"}"#)
        .unwrap_err()
        .to_string();
    assert!(e.contains("benchmark 'replica'") && e.contains("preset"), "{e}");
    let e = EnvConfig::from_json(r#"{"benchmark": "replica", "dataset": "episodes.jsonl"}"#).unwrap_err().to_string();
    assert!(e.contains("episodes.jsonl"), "{e}");
    let e = EnvConfig::from_json(r#"{"benchmark": "gibson"}"#).unwrap_err().to_string();
    assert!(e.contains("gibson") && e.contains("benchmark"), "{e}");
}
