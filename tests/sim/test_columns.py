"""The table's named columns and slices (`sim.columns`) select the columns their names say,
whatever order `COLUMNS` has."""

from screwbench.sim import columns as c


def _names(index):
    return c.COLUMNS[index] if isinstance(index, slice) else [c.COLUMNS[index]]


def test_each_named_column_and_slice_reads_the_columns_its_name_says():
    assert _names(c.TIME) == ["time_s"] and _names(c.DEPTH) == ["depth_mm"]
    assert _names(c.Q) == [f"q{i}_rad" for i in range(1, 7)]
    assert _names(c.WRENCH) == ["fx_n", "fy_n", "fz_n", "mx_nm", "my_nm", "mz_nm"]
    assert _names(c.FORCE) == _names(c.WRENCH)[:3] and _names(c.MOMENT) == _names(c.WRENCH)[3:]
    assert [_names(i)[0] for i in (c.FX, c.FY, c.FZ, c.MX, c.MY, c.MZ)] == _names(c.WRENCH)
    assert _names(c.DELTA_P) == ["dx_mm", "dy_mm", "dz_mm", "dthx_deg", "dthy_deg", "dthz_deg"]
    assert _names(c.DZ) == ["dz_mm"] and _names(c.DTHZ) == ["dthz_deg"]
    assert _names(c.PENETRATION) == ["penetration_mm"]
    assert _names(c.CONTACT_NORMAL) == ["contact_normal_n"]
    assert _names(c.GRIP_SLIP) == ["grip_slip_deg"]


def test_the_names_are_unique_and_the_index_is_their_position():
    assert len(set(c.COLUMNS)) == len(c.COLUMNS)
    assert all(c.COLUMNS[i] == name for name, i in c.COLUMN.items())
