//! One split of a SoundSpaces data folder, opened: its episodes and the graph of every scene they
//! use, read once; meshes and RIRs are read on demand.

use super::episodes::{read_split, SoundSpacesEpisode};
use super::graph::SceneGraph;
use super::rirs::{read_rir, BinauralRir};
use super::{pickle, points, Dataset, Layout};
use crate::audio::resample;
use crate::error::{Error, Result};
use crate::geometry::UpAxis;
use crate::nav::Heading;
use crate::scene::Scene;
use std::collections::BTreeMap;
use std::path::PathBuf;

/// A SoundSpaces split with the graphs of its scenes.
pub struct SoundSpacesData {
    /// Where the files are.
    pub layout: Layout,
    /// The split folder read (`train_telephone`, …).
    pub split: String,
    /// Its episodes, in file order.
    pub episodes: Vec<SoundSpacesEpisode>,
    /// The graph of every scene the episodes use, by scene name.
    pub graphs: BTreeMap<String, SceneGraph>,
}

impl SoundSpacesData {
    /// Opens split `split` of `dataset` under `root`: checks the layout, reads the episodes and
    /// the `points.txt` and `graph.pkl` of each scene they use. Errors name the file.
    pub fn open(root: impl Into<PathBuf>, dataset: Dataset, split: &str) -> Result<SoundSpacesData> {
        let layout = Layout::new(root, dataset);
        layout.check()?;
        let episodes = read_split(&layout, split)?;
        let mut graphs = BTreeMap::new();
        for episode in &episodes {
            if graphs.contains_key(&episode.scene) {
                continue;
            }
            let scene = &episode.scene;
            let points_file = layout.points_file(scene);
            if !points_file.is_file() {
                let (file, k) = &episode.origin;
                return Err(Error::format(
                    "SoundSpaces episodes",
                    file,
                    format!("episode {k}: scene '{scene}' has no '{}'", points_file.display()),
                ));
            }
            let rows = points::read_points(&points_file)?;
            let graph_file = layout.graph_file(scene);
            let pickled = pickle::read_graph(&graph_file)?;
            graphs.insert(scene.clone(), SceneGraph::build(dataset, &rows, &pickled, &graph_file)?);
        }
        Ok(SoundSpacesData { layout, split: split.to_string(), episodes, graphs })
    }

    /// The graph of `scene`.
    pub fn graph(&self, scene: &str) -> Result<&SceneGraph> {
        self.graphs
            .get(scene)
            .ok_or_else(|| Error::invalid("scene", scene, format!("is not in split '{}'", self.split)))
    }

    /// The mesh of `scene`, z up in the file, turned y up.
    pub fn scene(&self, scene: &str) -> Result<Scene> {
        Scene::from_file(self.layout.mesh_file(scene), UpAxis::Z)
    }

    /// The binaural RIR heard at our node `receiver` facing `heading` from the source above our
    /// node `source` of `scene`, resampled to `sample_rate_hz` if stored at another rate; `None`
    /// for silence (no file).
    pub fn rir(
        &self,
        scene: &str,
        receiver: u32,
        source: u32,
        heading: Heading,
        sample_rate_hz: u32,
    ) -> Result<Option<BinauralRir>> {
        let graph = self.graph(scene)?;
        let path = self.layout.rir_file(scene, graph.id_of_node(receiver)?, graph.id_of_node(source)?, heading);
        Ok(read_rir(&path)?.map(|(rir, rate)| match rate == sample_rate_hz {
            true => rir,
            false => BinauralRir {
                left: resample(&rir.left, rate, sample_rate_hz),
                right: resample(&rir.right, rate, sample_rate_hz),
            },
        }))
    }

    /// The WAV file of sound `name`.
    pub fn sound_file(&self, name: &str) -> PathBuf {
        self.layout.sounds_dir().join(format!("{name}.wav"))
    }
}
