"""mobimo.world: a world file's names as `mobimo world info` lists them, and the occupancy grid
from Python cell for cell the PGM `mobimo world map` writes (read here with a PGM reader of its
own: P5, occupied 0, free 254, unknown 205, first row the top of the map)."""
import numpy as np
import pytest

import mobimo
from conftest import SOURCE, cli_json

APARTMENT = str(SOURCE / "worlds" / "apartment.yaml")


def read_pgm(path):
    data = path.read_bytes()
    fields, pos = [], 0
    while len(fields) < 4:  # magic, width, height, maxval; '#' comments allowed
        while data[pos:pos + 1].isspace():
            pos += 1
        if data[pos:pos + 1] == b"#":
            pos = data.index(b"\n", pos) + 1
            continue
        end = pos
        while not data[end:end + 1].isspace():
            end += 1
        fields.append(data[pos:end])
        pos = end
    assert fields[0] == b"P5" and fields[3] == b"255"
    width, height = int(fields[1]), int(fields[2])
    pixels = np.frombuffer(data[pos + 1:pos + 1 + width * height], np.uint8)
    return pixels.reshape(height, width)


def test_world_names_equal_world_info():
    w = mobimo.world.load(APARTMENT)
    info = cli_json("world", "info", APARTMENT)
    assert w.rooms == [r["name"] for r in info["rooms"]]
    assert w.furniture == [f["name"] for f in info["furniture"]]
    assert w.objects == [o["name"] for o in info["objects"]]
    assert w.persons == [p["name"] for p in info["persons"]]


def test_grid_equals_the_cli_map(tmp_path):
    w = mobimo.world.load(APARTMENT)
    grid = mobimo.world.occupancy_grid(w, 0.05)
    out = cli_json("world", "map", APARTMENT, "--resolution", "0.05", "--out", str(tmp_path / "map.yaml"))
    assert (grid.width, grid.height) == (out["width"], out["height"])
    np.testing.assert_allclose(grid.origin, out["origin"])
    cells = grid.cells
    assert cells.shape == (grid.height, grid.width) and not cells.flags.writeable
    assert (cells == 100).sum() == out["occupied_cells"] and (cells == 0).sum() == out["free_cells"]
    pgm = read_pgm(tmp_path / "map.pgm")[::-1]  # the PGM's first row is the top (largest y)
    expected = np.select([cells == 100, cells == 0], [0, 254], 205)
    np.testing.assert_array_equal(pgm, expected)
    # the grid's geometry: a cell's centre lies in that cell
    ix, iy = grid.cell_of(grid.cell_center(3, 5))
    assert (ix, iy) == (3, 5)
    again = mobimo.world.load_occupancy_grid(str(tmp_path / "map.yaml"))
    np.testing.assert_array_equal(again.cells, cells)


def test_bad_worlds_raise_world_error():
    with pytest.raises(mobimo.WorldError, match="/nonexistent.yaml"):
        mobimo.world.load("/nonexistent.yaml")
    with pytest.raises(ValueError, match="resolution"):
        mobimo.world.occupancy_grid(mobimo.world.load(APARTMENT), 0.0)
