"""track: dem — rasters of known surfaces written here, paths off the grid, the exact run-out by quadrature.

Agreement (``python bench/dem_agreement.py`` prints it for cells of 2.5 to 20 m and
samples every 0.5 to 2 cells): on a bilinear surface the samples are exact and the run-out
is the exact one to the profile's own accuracy (1e-5 m); on a curved surface the samples
miss by at most h²/8 (|z_EE| + |z_NN|), second order in the cell size h.
"""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from analytic_dem import (
    CRS,
    START,
    bowl,
    exact_runout,
    path_point,
    profile_height,
    saddle,
    write_raster,
)
from click.testing import CliRunner
from conftest import modules_imported_by
from numpy.testing import assert_allclose

import runout
from runout.cases import with_values
from runout.cli import main
from runout.dem import MapPath

pytest.importorskip("rasterio")

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = str(ROOT / "cases" / "dem-gully.yaml")
PLANE = str(ROOT / "cases" / "planar-incline.yaml")
MU, RELEASE = 0.3, 20.0  # the paths start 20 m before x = 0 of the analytic line
ENDS = [list(map(float, path_point(x))) for x in (-RELEASE, 740.0)]


def dem_case(raster, mu=MU, **dem):
    """A dem case on ``raster`` along the analytic path (``points`` unless given), released at rest at x = 0."""
    dem = {"raster": str(raster), **({"points": ENDS} if "path" not in dem else {}), **dem}
    return runout.case_from_dict({"track": {"dem": dem}, "release": {"x": RELEASE}, "friction": {"mu": mu}})


def sampled_error(case) -> np.ndarray:
    ground = case.problem.track.ground
    return ground.z - profile_height(ground.x - RELEASE)


@pytest.fixture(scope="module")
def rasters(tmp_path_factory):
    folder = tmp_path_factory.mktemp("rasters")
    return {
        (name, cell): write_raster(folder / f"{name}-{cell:g}.tif", surface, cell)
        for name, surface in (("saddle", saddle), ("bowl", bowl))
        for cell in (10.0, 5.0)
    }


@pytest.fixture(scope="module")
def exact():
    return exact_runout(MU, 0.0)


def test_a_bilinear_surface_is_sampled_exactly_along_a_path_off_the_grid(rasters):
    case = dem_case(rasters["saddle", 10.0])
    assert np.max(np.abs(sampled_error(case))) < 1e-8


def test_samples_are_equally_spaced_at_most_spacing_apart_from_end_to_end(rasters):
    ground = dem_case(rasters["saddle", 10.0], spacing=13.0).problem.track.ground
    assert_allclose(np.diff(ground.x), 760.0 / 59)  # 760 m in ceil(760 / 13) = 59 steps
    assert (ground.x[0], ground.x[-1]) == (0.0, pytest.approx(760.0, abs=1e-9))
    default = dem_case(rasters["saddle", 5.0]).problem.track.ground
    assert_allclose(np.diff(default.x), 5.0)  # the cell size


@pytest.mark.parametrize("spacing", [1.0, 2.5, 5.0])
def test_any_spacing_finer_than_the_cells_reads_the_same_smooth_ground(rasters, spacing):
    """Cubic convolution is C¹: finer samples add no facets. On the 10 m bowl the stop moves by
    under 1 cm from the cell spacing (measured 1e-6 m), and the reading's smoothing is the raster's."""
    coarse = runout.simulate([dem_case(rasters["bowl", 10.0])])[0]
    fine = runout.simulate([dem_case(rasters["bowl", 10.0], spacing=spacing)])[0]
    assert fine.case.problem.track.ground.reading == "smooth"
    assert fine.case.problem.track.ground.smoothing == coarse.case.problem.track.ground.smoothing
    assert abs(fine.stop[0] - coarse.stop[0]) < 0.01
    assert fine.flights == ()


def test_the_bundled_example_stops_within_a_metre_whatever_the_spacing_up_to_the_cells():
    stops = [runout.simulate([with_values(runout.read_cases(EXAMPLE)[0], {"track.dem.spacing": spacing})])[0].stop[0]
             for spacing in (2.5, 5.0)]  # fmt: skip
    assert abs(stops[0] - stops[1]) < 1.0


def test_a_spacing_coarser_than_the_cells_that_misses_the_ground_is_refused():
    """At 10 m the spline through the 5 m gully's samples misses its rock lip by 0.72 m."""
    with pytest.raises(runout.CaseError, match=r"the smooth reading leaves the raster along the path by 0\.7\d* m"):
        with_values(runout.read_cases(EXAMPLE)[0], {"track.dem.spacing": 10.0})


def test_on_a_bilinear_surface_the_stop_is_the_exact_one(rasters, exact):
    result = runout.simulate([dem_case(rasters["saddle", 10.0])])[0]
    assert result.stop[0] - RELEASE == pytest.approx(exact[0], abs=1e-5)
    assert result.reversals == 0


def test_on_a_bilinear_surface_v_max_is_the_exact_one(rasters, exact):
    result = runout.simulate([dem_case(rasters["saddle", 10.0])])[0]
    assert result.v_max == pytest.approx(exact[1], abs=1e-6)


def test_on_a_tilted_plane_the_speed_at_the_path_end_is_the_closed_form(tmp_path):
    raster = write_raster(
        tmp_path / "plane.tif", lambda e, n: 900.0 - 0.3 * (e - START[0]) + 0.5 * (n - START[1]), 10.0
    )
    result = runout.simulate([dem_case(raster, mu=0.2, smoothing=0)])[0]
    gradient = 0.3 * math.cos(math.radians(30.0)) + 0.5 * math.sin(math.radians(30.0))  # falling along the path
    along = 760.0 - RELEASE
    assert result.v_foot == pytest.approx(math.sqrt(2.0 * 9.81 * along * (gradient - 0.2)), rel=1e-7)


@pytest.mark.parametrize("cell", [10.0, 5.0])
def test_a_quadratic_surface_is_sampled_exactly(rasters, cell):
    """Cubic convolution (Keys, a = −½) reproduces quadratics: the bowl, curved both ways, is exact."""
    assert np.max(np.abs(sampled_error(dem_case(rasters["bowl", cell])))) < 1e-8


def test_a_wavy_surface_is_sampled_to_third_order_in_the_cell_size(tmp_path):
    def wavy(easting, northing):
        e, n = easting - START[0], northing - START[1]
        return bowl(easting, northing) + 3.0 * np.sin(e / 37.0) * np.cos(n / 53.0)

    errors = []
    for cell in (10.0, 5.0):
        raster = write_raster(tmp_path / f"wavy-{cell:g}.tif", wavy, cell)
        ground = dem_case(raster, smoothing=0).problem.track.ground
        exact = wavy(*path_point(ground.x - RELEASE))
        errors.append(np.max(np.abs(ground.z - exact)))
    assert 6.0 < errors[0] / errors[1] < 10.0  # 2³


@pytest.mark.parametrize("cell", [10.0, 5.0])
def test_on_a_curved_surface_the_stop_agrees_to_second_order(rasters, exact, cell):
    result = runout.simulate([dem_case(rasters["bowl", cell])])[0]
    assert abs(result.stop[0] - RELEASE - exact[0]) < 1e-4 * cell * cell  # measured 6e-3 m at 10 m, 7e-4 m at 5 m


@pytest.mark.parametrize("cell", [10.0, 5.0])
def test_on_a_curved_surface_v_max_agrees(rasters, exact, cell):
    result = runout.simulate([dem_case(rasters["bowl", cell])])[0]
    assert abs(result.v_max - exact[1]) < 1e-3  # measured 4e-4 m/s at 10 m, 3e-4 m/s at 5 m


def _line_feature(vertices, crs=None) -> dict:
    document = {
        "type": "FeatureCollection",
        "features": [
            {"type": "Feature", "properties": {}, "geometry": {"type": "LineString", "coordinates": vertices}}
        ],
    }
    if crs is not None:
        document["crs"] = {"type": "name", "properties": {"name": crs}}
    return document


def _write_ogr(path, vertices, crs=CRS, driver="GPKG"):
    import pyogrio.raw
    import shapely

    geometry = np.array([shapely.to_wkb(shapely.LineString(vertices))], dtype=object)
    pyogrio.raw.write(path, geometry, [], [], geometry_type="LineString", crs=crs, driver=driver)
    return path


def test_every_kind_of_path_gives_the_same_ground(rasters, tmp_path):
    vertices = [ENDS[0], list(map(float, path_point(300.0))), [ENDS[1][0] + 40.0, ENDS[1][1] - 30.0]]  # a bend
    (tmp_path / "with-crs.geojson").write_text(json.dumps(_line_feature(vertices, "urn:ogc:def:crs:EPSG::32632")))
    (tmp_path / "without-crs.geojson").write_text(json.dumps(_line_feature(vertices)))
    paths = {
        "with-crs.geojson": tmp_path / "with-crs.geojson",
        "without-crs.geojson": tmp_path / "without-crs.geojson",
        "gpkg": _write_ogr(tmp_path / "line.gpkg", vertices),
        "shp": _write_ogr(tmp_path / "line.shp", vertices, driver="ESRI Shapefile"),
    }
    inline = dem_case(rasters["bowl", 10.0], points=vertices).problem.track.ground
    for name, path in paths.items():
        ground = dem_case(rasters["bowl", 10.0], path=str(path)).problem.track.ground
        assert_allclose(ground.z, inline.z, atol=0, rtol=0, err_msg=name)
    assert_allclose(inline.z, bowl(*MapPath(*np.array(vertices).T, CRS).position(inline.x)), atol=0.05)


def test_a_map_path_goes_round_its_bends_and_on_beyond_its_ends():
    path = MapPath([0.0, 30.0, 30.0, 30.0], [0.0, 40.0, 40.0, 0.0], CRS)  # 50 m, a vertex given twice, 40 m
    assert_allclose(path.distance, [0.0, 50.0, 90.0])
    assert_allclose(
        np.array(path.position([0.0, 25.0, 50.0, 70.0])), [[0.0, 15.0, 30.0, 30.0], [0.0, 20.0, 40.0, 20.0]]
    )
    assert_allclose(np.array(path.position([-10.0, 100.0])), [[-6.0, 30.0], [-8.0, -10.0]])
    assert_allclose(path.between(20.0, 60.0), [20.0, 50.0, 60.0])
    assert_allclose(path.between(60.0, 20.0), [60.0, 50.0, 20.0])


def test_the_stop_of_a_dem_case_is_on_the_map_and_other_stops_are_unchanged(rasters):
    record = runout.simulate([dem_case(rasters["bowl", 10.0])])[0].to_dict()
    easting, northing = path_point(record["stop"]["x"] - RELEASE)
    assert record["stop"]["easting"] == pytest.approx(easting, abs=1e-6)
    assert record["stop"]["northing"] == pytest.approx(northing, abs=1e-6)
    assert record["track"] == "dem"
    assert list(runout.simulate(runout.read_cases(PLANE))[0].to_dict()["stop"]) == ["x", "z"]


def test_a_csv_of_dem_and_other_cases_has_the_stop_on_the_map_in_its_own_columns():
    result = CliRunner().invoke(main, ["simulate", PLANE, EXAMPLE, "--format", "csv"])
    header, plane, dem = (line.split(",") for line in result.stdout.splitlines())
    columns = header.index("stop_easting"), header.index("stop_northing")
    assert [plane[index] for index in columns] == ["", ""]
    assert [round(float(dem[index])) for index in columns] == [652917, 5177541]


def test_geojson_of_the_bundled_example(tmp_path):
    import shapely.geometry

    target = tmp_path / "run.geojson"
    result = CliRunner().invoke(main, ["simulate", PLANE, EXAMPLE, "--format", "json", "--geojson", str(target)])
    assert result.exit_code == 0
    assert result.stderr.splitlines() == [
        "note: --geojson: 1 case without map coordinates skipped (only dem cases have them): planar incline",
        f"wrote {tmp_path / 'run-2.geojson'}",
    ]
    record = json.loads(result.stdout)[1]
    collection = json.loads((tmp_path / "run-2.geojson").read_text())
    assert collection["crs"] == {"type": "name", "properties": {"name": "urn:ogc:def:crs:EPSG::32632"}}
    kinds = [feature["properties"]["kind"] for feature in collection["features"]]
    assert {kind for kind in kinds if kind != "motion"} == {"path", "release", "foot", "takeoff", "landing", "stop"}
    assert all(shapely.geometry.shape(feature["geometry"]).is_valid for feature in collection["features"])
    assert all(feature["properties"]["name"] == record["name"] for feature in collection["features"])
    stop = collection["features"][kinds.index("stop")]
    assert stop["geometry"]["coordinates"] == [record["stop"][key] for key in ("easting", "northing", "z")]
    motion = [feature["properties"] for feature in collection["features"] if feature["properties"]["kind"] == "motion"]
    assert {item["phase"] for item in motion} == {"ground", "flight"}
    assert max(item["v"] for item in motion) == pytest.approx(record["v_max"], rel=0.02)  # means of the ends
    assert motion[0]["x_start"] == record["release"]["x"]
    assert motion[-1]["x_end"] == pytest.approx(record["stop"]["x"], abs=1e-9)
    takeoff = collection["features"][kinds.index("takeoff")]["properties"]
    assert takeoff["v"] == record["flights"][0]["takeoff"]["v"]


def test_the_profile_command_writes_a_ground_line_a_profile_case_reads_as_it_is(tmp_path):
    target = tmp_path / "ground.csv"
    written = CliRunner().invoke(main, ["profile", EXAMPLE, "--csv", str(target)])
    assert written.exit_code == 0
    assert written.stderr == f"wrote {target}: 203 points, x from 0 to 1009.19 m\n"
    assert target.read_text().splitlines()[0] == "x,z,easting,northing"
    (tmp_path / "profile.yaml").write_text(
        yaml.safe_dump({"track": {"profile": {"csv": "ground.csv"}}, "release": {"x": 60.0}, "friction": {"mu": 0.35}})
    )
    dem, profile = (
        runout.simulate(runout.read_cases(path))[0].to_dict() for path in (EXAMPLE, tmp_path / "profile.yaml")
    )
    changed = {key for key in dem if dem[key] != profile[key]}
    assert changed == {"name", "source", "track", "stop"}
    assert {key: value for key, value in dem["stop"].items() if key in ("x", "z")} == profile["stop"]


def test_the_profile_command_refuses_a_track_without_points():
    result = CliRunner().invoke(main, ["profile", PLANE, "--csv", "-"])
    assert result.exit_code == 1
    assert result.stderr == (
        f"error: {PLANE}: document 1: a plane track has no ground line of points (only dem and profile cases)\n"
    )


def _bad_inputs(folder: Path) -> dict:
    """Case files with one defect each: name to (the dem block, the file the error names, the error's words)."""
    write_raster(folder / "dem.tif", bowl, 10.0)
    _punch_hole(write_raster(folder / "nodata.tif", bowl, 10.0, nodata=-9999.0), path_point(300.0))
    write_raster(folder / "no-crs.tif", bowl, 10.0, crs=None)
    write_raster(folder / "degrees.tif", bowl, 10.0, crs="EPSG:4326")
    (folder / "text.tif").write_text("not a raster\n")
    (folder / "one.geojson").write_text(json.dumps(_line_feature([ENDS[0]])))
    (folder / "other-crs.geojson").write_text(json.dumps(_line_feature(ENDS, "EPSG:32633")))
    (folder / "broken.geojson").write_text("{not json")
    (folder / "lonlat.geojson").write_text(json.dumps(_line_feature([[9.01, 46.71], [9.02, 46.7]])))
    leaving = [ENDS[0], list(map(float, path_point(900.0)))]
    return {
        "leaves": ({"raster": "dem.tif", "points": leaving}, "dem.tif", "the path leaves the raster at 820 m along"),
        "nodata": ({"raster": "nodata.tif", "points": ENDS}, "nodata.tif", "no data at 300 m along the path"),
        "no-crs": ({"raster": "no-crs.tif", "points": ENDS}, "no-crs.tif", "has no coordinate reference system"),
        "degrees": ({"raster": "degrees.tif", "points": ENDS}, "degrees.tif", "is geographic, in degrees"),
        "unreadable": ({"raster": "text.tif", "points": ENDS}, "text.tif", "cannot read the raster"),
        "missing": ({"raster": "missing.tif", "points": ENDS}, "missing.tif", "cannot read the raster"),
        "one-vertex": ({"raster": "dem.tif", "path": "one.geojson"}, "one.geojson", "the path has 1 vertex"),
        "other-crs": ({"raster": "dem.tif", "path": "other-crs.geojson"}, "other-crs.geojson", "is in EPSG:32633"),
        "broken": ({"raster": "dem.tif", "path": "broken.geojson"}, "broken.geojson", "not a GeoJSON file"),
        "missing-path": ({"raster": "dem.tif", "path": "missing.gpkg"}, "missing.gpkg", "cannot read the path"),
        "lonlat": (
            {"raster": "dem.tif", "path": "lonlat.geojson"},
            "lonlat.geojson",
            "look like longitude and latitude",
        ),
    }


def _punch_hole(raster, point):
    """Makes the cell under ``point`` one without data."""
    import rasterio

    with rasterio.open(raster, "r+") as dataset:
        row, column = dataset.index(*point)
        values = dataset.read(1)
        values[row, column] = dataset.nodata
        dataset.write(values, 1)
    return raster


def test_bad_rasters_and_paths_are_one_line_each_naming_the_file_and_the_others_still_run(tmp_path):
    cases = _bad_inputs(tmp_path)
    for name, (dem, _, _) in cases.items():
        document = {"track": {"dem": dem}, "release": {"x": 20.0}, "friction": {"mu": MU}}
        (tmp_path / f"{name}.yaml").write_text(yaml.safe_dump(document))
    files = [str(tmp_path / f"{name}.yaml") for name in cases]
    result = CliRunner().invoke(main, ["simulate", *files, EXAMPLE, "--format", "jsonl"])
    assert result.exit_code == 1
    assert [json.loads(line)["name"] for line in result.stdout.splitlines()] == ["gully on a valley side (DEM)"]
    lines = result.stderr.splitlines()
    assert len(lines) == len(cases)
    for line, (name, (_, named, words)) in zip(lines, cases.items()):
        assert line.startswith(f"error: {tmp_path / name}.yaml: document 1: track.dem: {tmp_path / named}: "), line
        assert words in line, line


def test_inline_points_of_one_vertex_are_refused(rasters):
    with pytest.raises(runout.CaseError) as error:
        dem_case(rasters["bowl", 10.0], points=[ENDS[0], ENDS[0]])
    assert error.value.message == "the path has 1 distinct vertex: a line needs at least 2"
    assert error.value.key == "track.dem"


def test_degrees_are_refused_with_the_reason(tmp_path):
    raster = write_raster(tmp_path / "degrees.tif", bowl, 10.0, crs="EPSG:4326")
    with pytest.raises(runout.CaseError) as error:
        dem_case(raster)
    assert error.value.message == (
        f"{raster}: the raster's CRS EPSG:4326 is geographic, in degrees; slopes and run-out need metres in both"
        " directions: reproject it to a projected CRS (e.g. gdalwarp -t_srs EPSG:32632)"
    )


def test_a_path_in_another_crs_names_both(tmp_path):
    raster = write_raster(tmp_path / "dem.tif", bowl, 10.0)
    path = _write_ogr(tmp_path / "line.gpkg", ENDS, crs="EPSG:32633")
    with pytest.raises(runout.CaseError) as error:
        dem_case(raster, path=str(path))
    assert error.value.message == (
        f"{path}: the path is in EPSG:32633, the raster in EPSG:32632: they must share one projected CRS in metres"
        " (reproject the path to the raster's CRS)"
    )


def test_without_the_gis_extra_a_dem_case_says_how_to_install_it():
    code = (
        "import sys; sys.modules['rasterio'] = None; from click.testing import CliRunner; from runout.cli import main;"
        f"result = CliRunner().invoke(main, ['simulate', {EXAMPLE!r}, {PLANE!r}, '--format', 'jsonl']);"
        "print(result.exit_code); print(len(result.stdout.splitlines())); print(result.stderr, end='')"
    )
    output = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert output.splitlines() == [
        "1",
        "1",
        f"error: {EXAMPLE}: document 1: track.dem: a dem track needs the gis extra (rasterio, shapely, pyogrio;"
        " missing: rasterio): pip install 'runout[gis]'",
    ]


def test_other_cases_import_no_gis_library():
    gis = ["rasterio", "shapely", "pyogrio", "runout.dem"]
    profile = str(ROOT / "cases" / "profile-crest-launch.yaml")
    assert modules_imported_by(["simulate", PLANE, profile, "--format", "json"], gis) == []
    code = f"import sys, runout; runout.read_cases({PLANE!r}); print([m for m in {gis!r} if m in sys.modules])"
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout == "[]\n"


def test_geojson_of_an_unbounded_run_goes_on_beyond_the_path_and_has_no_stop():
    from runout.geojson import feature_collection

    case = with_values(runout.read_cases(EXAMPLE)[0], {"friction.mu": 0.0})
    collection = feature_collection(runout.simulate([case])[0])
    kinds = {feature["properties"]["kind"] for feature in collection["features"]}
    phases = {feature["properties"].get("phase") for feature in collection["features"]}
    assert "stop" not in kinds
    assert {"ground", "flight", "beyond path"} <= phases


def test_geojson_refuses_a_case_without_map_coordinates():
    from runout.geojson import feature_collection

    with pytest.raises(ValueError, match="planar incline: not a dem case: it has no map coordinates"):
        feature_collection(runout.simulate(runout.read_cases(PLANE))[0])


def test_a_smoothing_given_alone_keeps_a_dem_smooth(rasters):
    """A DEM's samples are a smooth surface's: smoothing 0 interpolates them; planes need reading: polyline."""
    smooth = dem_case(rasters["bowl", 10.0], smoothing=0).problem.track.ground
    planes = dem_case(rasters["bowl", 10.0], reading="polyline").problem.track.ground
    assert (smooth.reading, smooth.smoothing) == ("smooth", 0.0)
    assert planes.reading == "polyline"
