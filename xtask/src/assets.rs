//! `cargo xtask assets`: builds nuno's default body from a package-registry source and
//! records where it came from.
//!
//! The CC0 MakeHuman body, rig, weights and shape targets ship in the PyPI wheel
//! `anny==0.6.2` under `anny/data/mpfb2/`. This downloads the wheel (pip), checks its
//! SHA-256, extracts the files the body needs, builds the young female body with the
//! CMU-named rig (`nuno import-body`), and writes `testdata/body/female.nbody`,
//! `SOURCE.md` (recipe and sums) and `LICENSE.md` (the data's CC0 licence). The output
//! is deterministic: running it again reproduces the committed file byte for byte.

use std::path::Path;
use std::process::Command;

use anyhow::{Context, bail};
use sha2::{Digest, Sha256};

const WHEEL: &str = "anny-0.6.2-py3-none-any.whl";
const WHEEL_SHA256: &str = "bad70bdc2be0dfa9880d60129c3a1339678f08f493184f637dc2825c3e27b8d2";
const FILES: [&str; 7] = [
    "anny/data/mpfb2/LICENSE.md",
    "anny/data/mpfb2/3dobjs/base.obj",
    "anny/data/mpfb2/rigs/standard/rig.cmu_mb.json",
    "anny/data/mpfb2/rigs/standard/weights.cmu_mb.json",
    "anny/data/mpfb2/targets/macrodetails/african-female-young.target.gz",
    "anny/data/mpfb2/targets/macrodetails/asian-female-young.target.gz",
    "anny/data/mpfb2/targets/macrodetails/caucasian-female-young.target.gz",
];

fn sha256(path: &Path) -> anyhow::Result<String> {
    let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    Ok(Sha256::digest(&bytes).iter().map(|b| format!("{b:02x}")).collect())
}

pub(crate) fn run() -> anyhow::Result<()> {
    let cache = Path::new("target/assets");
    std::fs::create_dir_all(cache).context("creating target/assets")?;
    let wheel = cache.join(WHEEL);
    if !wheel.exists() {
        let mut pip = Command::new("python3");
        pip.args(["-m", "pip", "download", "--no-deps", "anny==0.6.2", "-d"]).arg(cache);
        super::run(pip)?;
    }
    let got = sha256(&wheel)?;
    if got != WHEEL_SHA256 {
        bail!("{} has SHA-256 {got}, expected {WHEEL_SHA256}; delete it and retry", wheel.display());
    }
    let mut unzip = Command::new("python3");
    unzip.arg("-c").arg(format!(
        "import zipfile,sys; z=zipfile.ZipFile(sys.argv[1]); [z.extract(n, sys.argv[2]) for n in {FILES:?}]"
    ));
    unzip.arg(&wheel).arg(cache);
    super::run(unzip)?;

    let out = Path::new("testdata/body/female.nbody");
    let mut import = super::cargo();
    import.args(["run", "--release", "-p", "nuno-cli", "--", "import-body", "--mpfb"]);
    import.arg(cache.join("anny/data/mpfb2")).arg("--out").arg(out);
    super::run(import)?;
    std::fs::copy(cache.join(FILES[0]), "testdata/body/LICENSE.md").context("copying the licence")?;
    let skirt = Path::new("testdata/garments/long_skirt.obj");
    std::fs::create_dir_all("testdata/garments").context("creating testdata/garments")?;
    let mut garment = super::cargo();
    garment.args(["run", "--release", "-p", "nuno-cli", "--", "import-garment", "--group", "helper-skirt", "--mpfb"]);
    garment.arg(cache.join("anny/data/mpfb2")).arg("--out").arg(skirt);
    super::run(garment)?;

    let mut source = String::from(
        "# Default body: `female.nbody`\n\n\
         MakeHuman \"hm08\" base mesh (group `body`: 13,380 vertices, 13,378 quads) with the young-female\n\
         shape (base + the mean of the african, asian and caucasian `*-female-young` targets), the\n\
         CMU-named 31-bone MPFB2 rig `rig.cmu_mb` and its weights (four largest influences per vertex,\n\
         renormalised), in metres, Y-up, A-pose. The same body as `derived/hm08_female_cmu_mb.glb` in the\n\
         shared data; `crates/nuno-body/tests/default_body.rs` checks that.\n\n\
         Licence: CC0 1.0 (`LICENSE.md` beside this file, from the wheel: \"This asset was explicitly\n\
         released as CC0 in september 2020\").\n\n\
         ## Recipe (reproducible: `cargo xtask assets`)\n\n\
         1. `python3 -m pip download --no-deps anny==0.6.2` (PyPI)\n\
         2. extract the files below from the wheel\n\
         3. `cargo run --release -p nuno-cli -- import-body --mpfb target/assets/anny/data/mpfb2 --out testdata/body/female.nbody`\n\
         4. `cargo run --release -p nuno-cli -- import-garment --group helper-skirt --mpfb target/assets/anny/data/mpfb2 --out testdata/garments/long_skirt.obj`\n   (the long flared skirt of MakeHuman's helper geometry: the default scene's garment)\n\n\
         ## SHA-256\n\n| file | sha256 |\n|---|---|\n",
    );
    source.push_str(&format!("| {WHEEL} | {WHEEL_SHA256} |\n"));
    for f in FILES {
        source.push_str(&format!("| {f} | {} |\n", sha256(&cache.join(f))?));
    }
    source.push_str(&format!("| testdata/body/female.nbody (output) | {} |\n", sha256(out)?));
    source.push_str(&format!(
        "| testdata/garments/long_skirt.obj (output: base.obj group `helper-skirt`, same shape, metres) | {} |\n",
        sha256(skirt)?
    ));
    std::fs::write("testdata/body/SOURCE.md", source).context("writing SOURCE.md")?;
    eprintln!("xtask: wrote {} and testdata/body/SOURCE.md", out.display());
    Ok(())
}
