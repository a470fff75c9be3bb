#!/usr/bin/env bash
# Regenerates every picture of docs/rendering.md with the brdfkit command line.
# Run from anywhere: tools/make_docs_images.sh  (builds the CLI in release mode first).
# The environment-map render needs ../shared/data/envmaps/grace_latlong.exr beside the repository.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -p brdfkit-cli
B="${CARGO_TARGET_DIR:-target}/release/brdfkit"
OUT=docs/images
GRACE=../shared/data/envmaps/grace_latlong.exr
mkdir -p "$OUT"

GOLD='{"type":"microfacet","distribution":{"type":"ggx","alpha":0.2},"fresnel":{"type":"conductor","material":"Au"}}'
GLASS='{"type":"rough-dielectric","eta":1.5,"distribution":{"type":"ggx","alpha":0.2}}'
BLINN='{"type":"blinn-phong","diffuse":[0.5,0.1,0.1],"specular":0.4,"exponent":20,"ambient":[0.05,0.01,0.01]}'

# The gallery: every model of the core under the built-in studio.
"$B" gallery --quiet --out "$OUT/gallery.png"

# One sphere, path traced, under the studio and under an HDR environment map.
"$B" render "$GOLD" --width 320 --height 320 --quiet --out "$OUT/render-gold-studio.png"
"$B" render "$GOLD" --env "$GRACE" --width 320 --height 320 --spp 256 --tonemap aces --quiet \
    --out "$OUT/render-gold-grace.png"
"$B" render "$GLASS" --env "$GRACE" --width 320 --height 320 --spp 256 --max-depth 8 --tonemap aces --quiet \
    --out "$OUT/render-glass-grace.png"

# Classic local shading (ambient + point lights), as in the slides of the seed.
"$B" render "$BLINN" --integrator local --light point:-4,4,6:60 --light point:5,1,3:15 --ambient 1 \
    --width 320 --height 320 --quiet --out "$OUT/render-blinn-local.png"

# Sweeps: a row over the GGX roughness, and a grid of Blinn-Phong exponent x specular weight.
"$B" sweep "$GOLD" --vary distribution.alpha=0.02,0.05,0.1,0.2,0.4,0.8 --cell 160 --quiet \
    --out "$OUT/sweep-alpha.png"
"$B" sweep "$BLINN" --vary exponent=5,20,80,320 --vary specular=0.1,0.4,0.8 --integrator local \
    --light point:-4,4,6:60 --cell 140 --title "Blinn-Phong: exponent across, specular down" --quiet \
    --out "$OUT/sweep-blinn-local.png"

# Lobes in polar form (rough glass fills the lower half: its transmission lobe), the
# half/difference-angle slice with its colour bar, and rho(theta_o) with error bars.
"$B" plot '{"type":"lambertian","reflectance":0.8}' \
    '{"type":"blinn-phong","diffuse":0.3,"specular":0.5,"exponent":40,"normalized":true}' "$GOLD" rough-glass \
    --labels lambertian,blinn-phong,ggx-gold,rough-glass --theta-i 45 --perpendicular --log 3 \
    --out "$OUT/plot-lobes.png" --out "$OUT/plot-lobes.svg"
"$B" slice "$GOLD" --size 256 --log 4 --colormap inferno --out "$OUT/slice-gold.png"
"$B" albedo "$GLASS" --steps 30 --samples 2000 --mode importance --plot "$OUT/albedo-glass.png" > /dev/null
echo "wrote $(ls "$OUT" | wc -l) files to $OUT"
