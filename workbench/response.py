"""Exact-delay responses of one output, batched over speeds and frequencies."""
from __future__ import annotations


from plants import ModelError
from plants.frequency import output_response, solve
from plants.model import Output


def output_rows(model, output):
    """The :class:`plants.Output` for a name, an Output, or a carbody position ρ (float)."""
    from plants.assembly import carbody_point_output
    if isinstance(output, Output):
        return output
    if isinstance(output, (int, float)) and not isinstance(output, bool):
        return carbody_point_output(model, float(output))
    try:
        return model.outputs[output]
    except KeyError:
        raise ModelError(f"unknown output {output!r}; expected one of {list(model.outputs)} "
                         "or a carbody position rho (float)") from None


def rail_response(model, output, speeds, omega, *, delays: bool = True, input_name="y_rf"):
    """Complex response of ``output`` per unit ``input_name``, shape (n_speeds, n_omega)."""
    o = output_rows(model, output)
    Q, d = solve(model, speeds, omega, (input_name,), delays=delays)
    return output_response(o, Q, d, omega, (input_name,))[..., 0]
