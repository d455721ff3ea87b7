"""Reading SDL text: the lexer, the parser and its recovery, and the fast path of bulk lists.

The parser is pure functions over a ``Reader`` (``src``, position, diagnostics sink); lower
modules never import higher ones: lexer, bulk < buffers < reader < lists < plain < declarations,
reader < blocks, and parser over them; ``bulk`` is the fast path's compiled loop once warmed up;
``spans`` re-reads one list to point inside it.
"""
