"""Editor tooling: the Pygments lexer (``pygmentize -l lrp``) and the language server
(``lrp lsp``). Built on `lrp.language`; nothing in the core imports it."""
