"""Template strings of the HTML report (inline CSS only: no external resources, no JavaScript).

Placeholders are ``str.format`` fields filled by ``fourdof.report.html`` with
already-escaped HTML; braces in the CSS are doubled.
"""

from __future__ import annotations

PAGE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{title}</title>
<style>
  body {{ font-family: -apple-system, "Segoe UI", Helvetica, Arial, sans-serif; color: #1d232a;
         max-width: 1180px; margin: 0 auto; padding: 24px 28px 60px; line-height: 1.4;
         background: #ffffff; }}
  h1 {{ font-size: 1.6em; margin: 0 0 4px; }}
  h2 {{ font-size: 1.25em; margin: 34px 0 8px; padding-bottom: 4px; border-bottom: 2px solid #2b5d8a; }}
  h3 {{ font-size: 1.02em; margin: 20px 0 6px; color: #2b5d8a; }}
  p.sub {{ margin: 0 0 14px; color: #55606b; }}
  table {{ border-collapse: collapse; margin: 6px 0 12px; font-size: 0.86em; }}
  th, td {{ border: 1px solid #cdd5dd; padding: 3px 8px; }}
  th {{ background: #eef3f8; text-align: left; font-weight: 600; }}
  td.n {{ text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }}
  tr.bad td {{ background: #fde8e8; }}
  tr.limit td {{ background: #fff6da; }}
  .headline {{ display: flex; flex-wrap: wrap; gap: 10px; margin: 10px 0 6px; }}
  .card {{ border: 1px solid #cdd5dd; border-radius: 6px; padding: 8px 12px; min-width: 150px;
           background: #f8fafc; }}
  .card .v {{ font-size: 1.25em; font-weight: 600; }}
  .card .k {{ font-size: 0.78em; color: #55606b; }}
  .note {{ font-size: 0.88em; color: #55606b; }}
  .warn {{ background: #fff6da; border-left: 4px solid #e0a800; padding: 6px 10px; }}
  ul.limits li {{ margin: 3px 0; }}
  img.plot {{ max-width: 100%; height: auto; border: 1px solid #e2e7ec; }}
  .cols {{ display: flex; flex-wrap: wrap; gap: 24px; }}
  footer {{ margin-top: 40px; font-size: 0.8em; color: #7a848e; }}
</style>
</head>
<body>
<h1>{title}</h1>
<p class="sub">{subtitle}</p>
{body}
<footer>{footer}</footer>
</body>
</html>
"""

SECTION = """<section id="{id}">
<h2>{heading}</h2>
{content}
</section>
"""

CARD = '<div class="card"><div class="v">{value}</div><div class="k">{key}</div></div>'

FIGURE = ('<figure><img class="plot" alt="{alt}" width="{width}" height="{height}" '
          'src="data:image/png;base64,{data}"><figcaption class="note">{caption}</figcaption>'
          '</figure>')
