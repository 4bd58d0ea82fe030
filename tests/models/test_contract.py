"""The models satisfy the written model contract (``models.contract``): both shipped ones and
the test-only seat car of another state width (``tests.models._wide_model``)."""

import ast
import pathlib

import numpy as np
import pytest

from macpherson_gym import sim_kernel
from macpherson_gym.envs import step_kernel
from macpherson_gym.models import contract, kernel_support, mcpherson, model_kernel, quarter_car
from tests.models import _wide_model

MODELS = [quarter_car, mcpherson, _wide_model]
SHIPPED = MODELS[:2]


@pytest.mark.parametrize("model", MODELS, ids=lambda m: m.__name__)
def test_the_model_exports_and_has_the_contract(model):
    assert isinstance(model, contract.SuspensionModel)
    assert set(contract.MODEL_API) <= set(model.__all__)
    assert all(hasattr(model, name) for name in model.__all__)


@pytest.mark.parametrize("model", MODELS, ids=lambda m: m.__name__)
def test_widths_follow_the_state_names(model):
    n, params = model.N_STATE, model.preset(next(iter(model.PRESETS)))
    assert n == len(model.STATE_NAMES)
    assert sim_kernel.full_width(model) == n + model.N_ACTUATORS == n + contract.N_ACTUATORS
    assert model.VERTICAL_SHIFT.shape == (n // 2,)
    a, b, e, c, d = model.linearize(params)
    assert a.shape == (n, n) and b.shape == (n, model.N_ACTUATORS) and e.shape == (n, 2)
    assert c.shape == (len(model.OUTPUT_NAMES), n) and d.shape == (len(model.OUTPUT_NAMES), 3)
    assert model.OUTPUT_NAMES == kernel_support.LINEAR_OUTPUTS
    state = np.zeros((3, n))
    assert model.derivatives(state, 0.0, 0.0, 0.0, params).shape == (3, n)
    assert tuple(model.outputs(state, 0.0, 0.0, 0.0, params)) == model.OUTPUT_KEYS
    assert model.equilibrium(params).shape == (n,)


@pytest.mark.parametrize("model", MODELS, ids=lambda m: m.__name__)
def test_every_output_of_the_row_is_written(model):
    params = model.preset(next(iter(model.PRESETS)))
    packed, state = params.packed[None, :], np.full((1, model.N_STATE), 0.01)
    n = model.N_STATE + len(kernel_support.OUTPUTS) + 1
    out = np.full((1, n), np.nan)  # what a model leaves out stays NaN
    one = np.ones(1)
    loop = getattr(model_kernel.kernel_module(model), "evaluate_loop", model_kernel._evaluate_loop)
    loop(model.MODEL_ID, packed, state, 100 * one, 0.02 * one, one, False, out)
    assert np.all(np.isfinite(out))
    rows = model_kernel.evaluate_model_rows(model, params.packed, state[0], 100.0, 0.02, 1.0)
    np.testing.assert_array_equal(rows, out[0])


@pytest.mark.parametrize("model", SHIPPED, ids=lambda m: m.__name__)
def test_the_shipped_models_share_the_dispatch_kernels(model):
    assert sim_kernel.full_width(model) == sim_kernel.N_FULL == model_kernel.N_STATE + 1
    assert step_kernel.kernels_for(model) == (step_kernel.step_serial, step_kernel.step_parallel)
    assert sim_kernel.row_kernels(model) == (sim_kernel.derivative_rows, sim_kernel.step_rows)


def test_no_model_takes_shared_constants_from_another_model():
    folder = pathlib.Path(mcpherson.__file__).parent
    for path in folder.glob("mcpherson*.py"):
        tree = ast.parse(path.read_text())
        sources = [n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)]
        assert "quarter_car" not in sources and "quarter_car_kernel" not in sources, path
