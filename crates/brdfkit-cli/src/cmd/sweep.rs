//! `brdfkit sweep MATERIAL --vary FIELD=v1,v2,...`: a labelled row (or, with a second `--vary`,
//! a grid) of spheres, each the material with one field changed.

use super::render::{LightArgs, OutputArgs, check_output, render_with_progress, with_progress};
use crate::common;
use anyhow::{Result, anyhow};
use brdfkit_render::Scene;
use brdfkit_render::compose::{GridLayout, Vary, cells_tile_count, labelled_grid, render_cells, sweep_materials};
use brdfkit_render::image::{OutputKind, output_kind};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Material: a .json/.toml file or inline JSON
    material: String,
    /// FIELD=v1,v2,...: a dotted path into the material description (distribution.alpha,
    /// specular, components[1].weight) and its values (numbers, [r,g,b], names). Give it twice
    /// for a grid: the first varies along the rows, the second down the columns
    #[arg(long, required = true, value_name = "FIELD=VALUES", allow_hyphen_values = true)]
    vary: Vec<String>,
    #[command(flatten)]
    light: LightArgs,
    /// Size of each sphere's cell in pixels, [16, 2048]
    #[arg(long, default_value_t = 192, value_parser = crate::args::whole(16, 2048), allow_negative_numbers = true)]
    cell: usize,
    /// Title over the picture (PNG only); none by default
    #[arg(long)]
    title: Option<String>,
    /// Put all the spheres in one scene, where they reflect each other (by default each is
    /// rendered alone)
    #[arg(long)]
    shared_scene: bool,
    /// Output: .png (labelled) or .exr (linear radiance, no labels)
    #[arg(long)]
    out: PathBuf,
    #[command(flatten)]
    output: OutputArgs,
}

pub fn run(a: Args) -> Result<()> {
    let (loaded, _) = common::material(&a.material)?;
    let mut inputs = common::material_inputs(&a.material);
    inputs.extend(a.light.input());
    check_output(&a.out, &["png", "exr"], &inputs)?;
    let ex = a.output.parse(&a.out)?;
    if a.title.is_some() && output_kind(&a.out).ok() == Some(OutputKind::Exr) {
        return Err(anyhow!(
            "--title applies to PNG output only; '{}' is EXR, written without labels",
            a.out.display()
        ));
    }
    let varies: Vec<Vary> =
        a.vary.iter().map(|v| Vary::parse(v)).collect::<Result<_, _>>().map_err(|e| anyhow!("{e}"))?;
    let sweep =
        sweep_materials(&loaded.desc.to_value(), &varies, loaded.base.as_deref()).map_err(|e| anyhow!("{e}"))?;
    let lit = a.light.resolve()?;
    let exposure = lit.exposure(ex.stops, &a.out, a.output.quiet);
    let labels: Vec<String> = sweep.cells.iter().map(|c| c.label.clone()).collect();
    let bsdfs: Vec<_> = sweep.cells.into_iter().map(|c| c.bsdf).collect();
    let image = if a.shared_scene {
        let mut scene = Scene::grid(bsdfs, sweep.cols, a.cell, lit.env.clone());
        scene.lights = lit.lights.clone();
        scene.ambient = lit.ambient;
        scene.show_background = lit.show_background;
        render_with_progress(&scene, &lit.settings, a.output.quiet, "sweep")?.image
    } else {
        lit.settings.validate(a.cell, a.cell).map_err(|e| anyhow!("{e}"))?;
        let cells = lit.cells();
        with_progress(cells_tile_count(bsdfs.len(), a.cell), a.output.quiet, "sweep", |done| {
            render_cells(&bsdfs, sweep.cols, a.cell, &cells, &lit.settings, Some(done)).map_err(|e| anyhow!("{e}"))
        })?
    };
    match output_kind(&a.out).map_err(|e| anyhow!("{e}"))? {
        OutputKind::Exr => image.save(&a.out, exposure, ex.tonemap).map_err(|e| anyhow!("{e}")),
        OutputKind::Png => {
            let layout = GridLayout {
                cols: sweep.cols,
                rows: sweep.rows,
                cell: a.cell,
                labels: &labels,
                title: a.title.as_deref(),
            };
            labelled_grid(&image, &layout, exposure, ex.tonemap).save_png(&a.out).map_err(|e| anyhow!("{e}"))
        }
    }
}
