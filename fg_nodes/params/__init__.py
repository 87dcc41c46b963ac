"""One typed parameter model per board (see :mod:`fg_nodes.params.model`)."""

from fg_nodes.params.model import BoardParams, ParamsError, declare_params

__all__ = ["BoardParams", "ParamsError", "declare_params"]
