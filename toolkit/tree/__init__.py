"""The tree model, the one safe XML parser, serialization and candidate extraction.

Every tool reads trees through :func:`toolkit.tree.parse.parse_document` (or
:func:`toolkit.tree.xmlsafe.parse_xml` when it needs the raw element tree, as
migration does to keep comments); nothing else in the project calls an XML
parser directly.
"""
