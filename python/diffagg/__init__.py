"""diffagg: diffusion-based aggregation between particle clouds and OpenFOAM meshes.

The Python half of the toolkit: fast OpenFOAM field and cloud I/O, case set-up, test scenes,
and a runner for the ``diffusionAggregate`` utility (serial or MPI-parallel).
"""

from ._case import (
    decomposition_settings,
    ensure_decompose_par_dict,
    write_aggregate_dict,
    write_control_dict,
    write_decompose_par_dict,
    write_dictionary,
    write_fv_schemes,
    write_fv_solution,
)
from ._cloud import Cloud, cloud_path, read_cloud, read_particle_field, write_cloud
from ._env import apply_foam_environment, env_file, foam_environment
from ._exceptions import ConfigError, DiffaggError, FoamError, ReadError, WriteError
from ._foamio import (
    format_entries,
    read_boundary,
    read_field_list,
    read_header,
    read_vol_field,
    write_boundary,
    write_field_list,
    write_vol_field,
)
from ._runner import (
    cell_centres,
    cell_volumes,
    output_fields,
    read_field,
    read_summary,
    run_aggregate,
    run_application,
)
from ._scenes import (
    box_mesh,
    check_mesh,
    lattice_cloud,
    random_cloud,
    tet_mesh,
    triangle_prism_mesh,
)

__version__ = "0.1.0"

__all__ = [
    "Cloud",
    "ConfigError",
    "DiffaggError",
    "FoamError",
    "ReadError",
    "WriteError",
    "__version__",
    "apply_foam_environment",
    "box_mesh",
    "cell_centres",
    "cell_volumes",
    "check_mesh",
    "cloud_path",
    "decomposition_settings",
    "ensure_decompose_par_dict",
    "env_file",
    "foam_environment",
    "format_entries",
    "lattice_cloud",
    "output_fields",
    "random_cloud",
    "read_boundary",
    "read_cloud",
    "read_field",
    "read_field_list",
    "read_header",
    "read_particle_field",
    "read_summary",
    "read_vol_field",
    "run_aggregate",
    "run_application",
    "tet_mesh",
    "triangle_prism_mesh",
    "write_aggregate_dict",
    "write_boundary",
    "write_cloud",
    "write_control_dict",
    "write_decompose_par_dict",
    "write_dictionary",
    "write_field_list",
    "write_fv_schemes",
    "write_fv_solution",
    "write_vol_field",
]
