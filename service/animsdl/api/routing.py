"""The route class of every API router (``Route``): what FastAPI would work out on every request,
worked out once per route when the app is built.

* **Single-valued query parameters.** A parameter that takes one value but was given several
  (``?format=json&format=text``) is refused with a 422 problem: FastAPI would keep the last
  silently, so a client that meant the first would get what it did not ask for. Parameters that
  repeat by design (``node``, ``channel``) are lists and pass. The names are found once per
  route, and a query that names nothing twice (the common case) is let through at once.
* **A handler called directly.** FastAPI's ``solve_dependencies`` walks a handler's dependency
  graph on every request (cache keys, scopes, generator and security checks, one parameter
  lookup per kind and dependency): about half the event loop's CPU for a small request. A
  handler that answers a ``Response`` itself and whose dependencies are async functions of the
  ``Request`` alone (``ServicesDep``, ``UploadsDep``, ``DeadlineDep``) is called by a plan made
  when the route is built: its path, query, header and cookie parameters validated by FastAPI's
  own ``request_params_to_args``, its dependencies awaited in FastAPI's order, once each.
  Whatever else could differ goes through FastAPI's handler, which answers exactly as before: a
  request whose parameters do not validate (its 422, after the same dependencies), a request
  while ``app.dependency_overrides`` is set (the tests'), and every other handler.
"""

from __future__ import annotations

import collections.abc
import copy
import inspect
import types
import typing
from collections.abc import Callable, Coroutine, Mapping
from dataclasses import dataclass
from typing import Any

import fastapi.routing
from fastapi import Request
from fastapi.dependencies.models import Dependant
from fastapi.dependencies.utils import request_params_to_args
from fastapi.responses import Response
from fastapi.routing import APIRoute
from starlette.datastructures import QueryParams

from .problems import ProblemError

__all__ = ["Route", "lean_plan", "repeated_scalars", "scalar_query_names"]

Handler = Callable[[Request], Coroutine[Any, Any, Response]]
_Dependency = Callable[[Request], Coroutine[Any, Any, Any]]

_SEQUENCES = (list, tuple, set, frozenset, collections.abc.Sequence)


def _is_sequence(annotation: Any) -> bool:
    """Whether a parameter's annotation takes several values (``list[str] | None`` does)."""
    origin = typing.get_origin(annotation)
    if origin in (typing.Union, types.UnionType, typing.Annotated):
        return any(_is_sequence(argument) for argument in typing.get_args(annotation))
    return origin in _SEQUENCES or annotation in _SEQUENCES


def scalar_query_names(dependant: Dependant) -> frozenset[str]:
    """The query parameters of a handler and its dependencies that take one value each."""
    names: set[str] = set()
    pending = [dependant]
    while pending:
        current = pending.pop()
        names.update(f.alias for f in current.query_params if not _is_sequence(f.field_info.annotation))
        pending.extend(current.dependencies)
    return frozenset(names)


def repeated_scalars(request: Request, names: frozenset[str]) -> None:
    """Refuse a single-valued query parameter (of ``names``) given several values."""
    query = request.query_params
    if len(query) == len(query.multi_items()):  # no name given twice: the common case, at once
        return
    repeated = sorted(name for name in names if len(query.getlist(name)) > 1)
    if repeated:
        raise ProblemError(
            "unprocessable",
            "invalid request parameters: " + ", ".join(f"query.{name}" for name in repeated),
            errors=[
                {
                    "loc": ["query", name],
                    "msg": f"given {len(query.getlist(name))} times; it takes one value",
                    "type": "repeated_parameter",
                }
                for name in repeated
            ],
        )


@dataclass(frozen=True, slots=True)
class LeanPlan:
    """How to call a handler without FastAPI's dependency solving (``lean_plan``)."""

    call: Callable[..., Coroutine[Any, Any, Any]]
    #: Each dependency in FastAPI's order: the argument it fills (None: only run) and its call.
    dependencies: tuple[tuple[str | None, _Dependency], ...]
    path_params: tuple[Any, ...]
    query_params: tuple[Any, ...]
    header_params: tuple[Any, ...]
    cookie_params: tuple[Any, ...]
    request_name: str | None
    #: The query parameters of a request without a query string (the page's, most clients'):
    #: their defaults, validated once when the route is built; None if one is required.
    without_query: dict[str, Any] | None


def _answers_a_response(call: Callable[..., Any]) -> bool:
    try:
        returned = typing.get_type_hints(call).get("return")
    except (NameError, TypeError):
        return False
    return isinstance(returned, type) and issubclass(returned, Response)


def _asks_more(dependant: Dependant) -> bool:
    """Whether a dependant asks for more than parameters and the request: a body, the
    connection, the response, background tasks, security, a concurrency limit."""
    return bool(
        dependant.body_params
        or dependant.websocket_param_name
        or dependant.http_connection_param_name
        or dependant.response_param_name
        or dependant.background_tasks_param_name
        or dependant.security_scopes_param_name
        or dependant.own_oauth_scopes
        or dependant.parent_oauth_scopes
        or dependant.concurrency is not None
    )


def _request_only(dependant: Dependant) -> bool:
    """A dependency FastAPI would only call with the request: an async function of the
    ``Request`` alone, without parameters, dependencies or a scope of its own."""
    return (
        inspect.iscoroutinefunction(dependant.call)
        and dependant.request_param_name is not None
        and not _asks_more(dependant)
        and not (dependant.dependencies or dependant.path_params or dependant.query_params)
        and not (dependant.header_params or dependant.cookie_params)
        and dependant.scope in (None, "function", "request")
    )


def lean_plan(dependant: Dependant, has_body_field: bool) -> LeanPlan | None:
    """The plan of a handler FastAPI's dependency solving adds nothing to, or None."""
    call = dependant.call
    if call is None or has_body_field or not inspect.iscoroutinefunction(call):
        return None
    if _asks_more(dependant) or not _answers_a_response(call):
        return None
    if not all(_request_only(d) for d in dependant.dependencies):
        return None
    dependencies = [(d.name, typing.cast(_Dependency, d.call)) for d in dependant.dependencies]
    if len({id(c) for _, c in dependencies}) != len(dependencies):  # FastAPI calls a repeated one once
        return None
    defaults, errors = request_params_to_args(dependant.query_params, QueryParams(""))
    return LeanPlan(
        call=call,
        dependencies=tuple(dependencies),
        path_params=tuple(dependant.path_params),
        query_params=tuple(dependant.query_params),
        header_params=tuple(dependant.header_params),
        cookie_params=tuple(dependant.cookie_params),
        request_name=dependant.request_param_name,
        without_query=None if errors else defaults,
    )


def _parameters(plan: LeanPlan, request: Request) -> dict[str, Any] | None:
    """The handler's parameters, validated as FastAPI does; None when any fails."""
    values: dict[str, Any] = {}
    query: tuple[Any, ...] = plan.query_params
    if query and plan.without_query is not None and not request.scope.get("query_string"):
        values.update(copy.deepcopy(plan.without_query))  # FastAPI copies each default too
        query = ()
    sources: tuple[tuple[tuple[Any, ...], Callable[[], Mapping[str, Any]]], ...] = (
        (plan.path_params, lambda: request.path_params),
        (query, lambda: request.query_params),
        (plan.header_params, lambda: request.headers),
        (plan.cookie_params, lambda: request.cookies),
    )
    for fields, received in sources:
        if fields:
            found, errors = request_params_to_args(list(fields), received())
            if errors:
                return None
            values.update(found)
    return values


def _lean_handler(plan: LeanPlan, fallback: Handler, overrides: Any) -> Handler:
    async def app(request: Request) -> Response:
        if overrides is not None and overrides.dependency_overrides:
            return await fallback(request)
        values = _parameters(plan, request)
        if values is None:
            return await fallback(request)  # its 422, after the dependencies, as always
        for name, dependency in plan.dependencies:
            solved = await dependency(request)
            if name is not None:
                values[name] = solved
        if plan.request_name is not None:
            values[plan.request_name] = request
        response = await plan.call(**values)
        if not isinstance(response, Response):
            raise TypeError(f"{plan.call.__qualname__} answered {type(response).__name__}, not a Response")
        return response

    return app


def _effective(route: APIRoute) -> Any:
    """What FastAPI builds this route's handler from: the route, or the context of the router it
    is included through (its prefix and dependencies too), as ``APIRoute.get_route_handler``
    finds it (a private variable of FastAPI's, absent from versions that copy included routes)."""
    variable = getattr(fastapi.routing, "_effective_route_context_var", None)
    context = variable.get() if variable is not None else None
    if context is not None and getattr(context, "original_route", None) is route:
        return context
    return route


class Route(APIRoute):
    """An ``APIRoute`` that refuses repeated single-valued query parameters and calls a handler
    directly where FastAPI's dependency solving adds nothing (the module's docstring)."""

    def get_route_handler(self) -> Handler:
        fallback = super().get_route_handler()
        effective = _effective(self)
        dependant: Dependant = effective.dependant
        names = scalar_query_names(dependant)
        plan = lean_plan(dependant, effective.body_field is not None)
        handler = (
            fallback
            if plan is None
            else _lean_handler(plan, fallback, effective.dependency_overrides_provider)
        )

        async def app(request: Request) -> Response:
            repeated_scalars(request, names)
            return await handler(request)

        return app
