#include "web/report/templates.h"

namespace fftune::report::templates {

// Layout: {{title}}, {{{content}}} (already rendered HTML). Print stylesheet: no navigation,
// figures not split across pages, links printed after their text.
const char* const kLayout = R"HTML(<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<link rel="icon" href="data:,">
{{#refresh}}<meta http-equiv="refresh" content="{{refresh}}">{{/refresh}}
<title>{{title}} — fftune</title>
<style>
  :root { --fg: #1b1f24; --muted: #5a6472; --line: #d9dee5; --accent: #1f5fa8; }
  * { box-sizing: border-box; }
  body { font-family: "DejaVu Sans", "Helvetica Neue", Arial, sans-serif; color: var(--fg); margin: 0; line-height: 1.45; }
  header { background: #13294b; color: #fff; padding: 0.6rem 1.5rem; display: flex; gap: 1.5rem; align-items: baseline; }
  header a { color: #fff; text-decoration: none; }
  header .brand { font-weight: bold; font-size: 1.15rem; }
  main { max-width: 1200px; margin: 0 auto; padding: 1rem 1.5rem 3rem; }
  h1 { font-size: 1.5rem; margin: 0.6rem 0 0.3rem; }
  h2 { font-size: 1.15rem; margin: 1.6rem 0 0.5rem; border-bottom: 1px solid var(--line); padding-bottom: 0.2rem; }
  p.muted, .muted { color: var(--muted); }
  table { border-collapse: collapse; width: 100%; font-size: 0.92rem; }
  th, td { text-align: left; padding: 0.35rem 0.6rem; border-bottom: 1px solid var(--line); vertical-align: top; }
  th { background: #f3f5f8; font-weight: 600; }
  td.num, th.num { text-align: right; font-variant-numeric: tabular-nums; }
  dl.facts { display: grid; grid-template-columns: max-content 1fr; gap: 0.2rem 1.2rem; margin: 0.4rem 0; }
  dl.facts dt { color: var(--muted); }
  dl.facts dd { margin: 0; }
  figure { margin: 0.8rem 0; }
  figure img { max-width: 100%; height: auto; border: 1px solid var(--line); }
  figcaption { font-size: 0.85rem; color: var(--muted); }
  a { color: var(--accent); }
  .trial-plots { display: grid; grid-template-columns: repeat(auto-fill, minmax(480px, 1fr)); gap: 1rem; }
  .pages a, .pages span { margin-right: 0.6rem; }
  form.filters { display: flex; flex-wrap: wrap; gap: 0.4rem 1rem; align-items: baseline; margin: 0.6rem 0; padding: 0.5rem 0.7rem; background: #f3f5f8; border: 1px solid var(--line); }
  form.filters label { color: var(--muted); font-size: 0.9rem; }
  p.message { background: #fff4e5; border: 1px solid #e8a33d; padding: 0.5rem 0.7rem; }
  code, .mono { font-family: "DejaVu Sans Mono", monospace; font-size: 0.85rem; word-break: break-all; }
  @media print {
    header, .pages, .noprint { display: none; }
    main { max-width: none; padding: 0; }
    figure, table { break-inside: avoid; }
    a { color: inherit; text-decoration: none; }
    h2 { break-after: avoid; }
  }
</style>
</head>
<body>
<header><a class="brand" href="/reports">fftune</a><a href="/reports">History</a><a href="/api/v1/health">API health</a></header>
<main>
{{{content}}}
</main>
</body>
</html>
)HTML";

const char* const kTrialsTable = R"HTML(<table>
<thead><tr><th>trial</th>{{#show_axis}}<th>axis</th>{{/show_axis}}<th>reference</th><th>source</th><th class="num">samples</th><th class="num">RMS error</th><th class="num">max |e|</th><th>created</th><th>data</th></tr></thead>
<tbody>
{{#trials}}<tr><td><a href="{{plot_large_href}}">#{{id}}</a></td>{{#show_axis}}<td><a href="{{axis_href}}">{{axis}}</a></td>{{/show_axis}}<td>{{reference}}</td><td>{{source}}</td><td class="num">{{length}}</td><td class="num">{{rms}}</td><td class="num">{{max}}</td><td>{{created_at}}</td><td><a href="{{csv_href}}">CSV</a> · <a href="{{json_href}}">JSON</a></td></tr>
{{/trials}}
{{^trials}}<tr><td colspan="9" class="muted">No trials yet.</td></tr>{{/trials}}
</tbody>
</table>)HTML";

const char* const kActivitySections = R"HTML({{#sections}}
<h2 id="{{anchor}}">{{heading}} ({{total}})</h2>
{{#note}}<p class="muted">{{note}}</p>{{/note}}
{{^note}}<table class="activity" data-section="{{anchor}}">
<thead><tr><th>id</th><th>axis</th><th>{{kind_header}}</th><th>status</th><th>detail</th><th>user</th><th>created</th></tr></thead>
<tbody>
{{#rows}}<tr><td><a href="{{href}}">#{{id}}</a></td><td><a href="{{axis_href}}">{{axis}}</a></td><td>{{kind}}</td><td>{{status}}</td><td>{{detail}}</td><td>{{user}}</td><td>{{created_at}}</td></tr>
{{/rows}}
{{^rows}}<tr><td colspan="7" class="muted">{{empty_text}}</td></tr>{{/rows}}
</tbody>
</table>
<p class="noprint">{{#more_href}}<a href="{{more_href}}">all {{total}} →</a> · {{/more_href}}{{#csv_href}}<a href="{{csv_href}}">download as CSV</a>{{/csv_href}}</p>
<p class="pages">{{#pages}}<a href="{{href}}">{{text}}</a>{{/pages}}</p>
{{/note}}
{{/sections}}
)HTML";

const char* const kIndex = R"HTML(<h1>Tuning history</h1>
<p class="muted">fftune {{version}} · storage {{storage}} · {{subtitle}}</p>
<form class="filters noprint" method="get" action="/reports">
{{#filter}}
<label>axis <select name="axis">{{#axes}}<option value="{{value}}"{{#selected}} selected{{/selected}}>{{text}}</option>{{/axes}}</select></label>
<label>user <input name="user" value="{{user}}" size="10"></label>
<label>kind <input name="kind" value="{{kind}}" size="12" placeholder="pipeline, noilc, mdi…"></label>
<label>status <input name="status" value="{{status}}" size="10" placeholder="succeeded…"></label>
<label>from <input type="date" name="from" value="{{from}}"></label>
<label>to <input type="date" name="to" value="{{to}}"></label>
{{/filter}}
{{#section}}<input type="hidden" name="section" value="{{section}}">{{/section}}
<button type="submit">Filter</button>{{#filter_active}} <a href="/reports">clear</a>{{/filter_active}}
</form>
{{#filter_message}}<p class="message" role="alert">{{filter_message}}</p>{{/filter_message}}
{{#show_axes}}
<h2 id="axes">Axes ({{axes_total}})</h2>
<table>
<thead><tr><th>axis</th><th>preset</th><th class="num">sample time</th><th>inputs × outputs</th><th>structure</th><th class="num">crossover</th><th>created</th></tr></thead>
<tbody>
{{#axes}}<tr><td><a href="{{href}}">{{name}}</a></td><td>{{preset}}</td><td class="num">{{sample_time}}</td><td>{{channels}}</td><td>{{structure}}</td><td class="num">{{crossover}}</td><td>{{created_at}}</td></tr>
{{/axes}}
{{^axes}}<tr><td colspan="7" class="muted">No axes yet. Create one with <code>POST /api/v1/axes</code>.</td></tr>{{/axes}}
</tbody>
</table>
{{/show_axes}}
{{> activity_sections}}
{{#show_trials}}
<h2 id="trials">Trials ({{trials_total}})</h2>
{{#trials_note}}<p class="muted">{{trials_note}}</p>{{/trials_note}}
{{^trials_note}}{{> trials_table}}
<p class="noprint">{{#trials_more_href}}<a href="{{trials_more_href}}">all {{trials_total}} →</a> · {{/trials_more_href}}{{#trials_csv_href}}<a href="{{trials_csv_href}}">download as CSV</a>{{/trials_csv_href}}</p>
<p class="pages">{{#trial_pages}}<a href="{{href}}">{{text}}</a>{{/trial_pages}}</p>{{/trials_note}}
{{/show_trials}}
)HTML";

const char* const kAxis = R"HTML(<h1>{{title}}</h1>
<p class="muted">{{description}}</p>
<dl class="facts">
{{#facts}}<dt>{{key}}</dt><dd>{{value}}</dd>
{{/facts}}
</dl>
<h2>Feedback loop</h2>
<dl class="facts">
{{#loop}}<dt>{{key}}</dt><dd>{{value}}</dd>
{{/loop}}
</dl>
<figure>
<a href="{{bode_large_href}}"><img src="{{bode_href}}" width="1000" height="900" alt="Bode plot of plant, controller, open loop, sensitivity and complementary sensitivity of {{name}}"></a>
<figcaption>Plant P, feedback controller K, open loop L = P K, sensitivity S and complementary sensitivity T of the nominal model; gain crossover marked. <a href="{{bode_large_href}}">Larger rendering</a> · <a href="{{bode_href}}?format=csv">data (CSV)</a>.</figcaption>
</figure>
<h2>Models</h2>
<dl class="facts">
{{#models}}<dt>{{key}}</dt><dd class="mono">{{value}}</dd>
{{/models}}
</dl>
{{#evaluations}}<h2 id="evaluations">Evaluated error over time</h2>
<figure><a href="{{large_href}}"><img src="{{src}}" width="{{width}}" height="{{height}}" alt="{{alt}}"></a>
<figcaption>{{caption}} <a href="{{large_href}}">Larger rendering</a> · <a href="{{data_href}}">data (CSV)</a>.</figcaption></figure>
{{/evaluations}}
{{#compare_href}}<p class="noprint"><a href="{{compare_href}}">Compare its newest controllers side by side</a> on the references they were evaluated on.</p>{{/compare_href}}
{{> activity_sections}}
<h2 id="trials">Trials ({{trials_total}})</h2>
{{> trials_table}}
<p class="pages">{{#pages}}<a href="{{href}}">{{text}}</a>{{/pages}}</p>
<div class="trial-plots">
{{#trials}}<figure><a href="{{plot_large_href}}"><img src="{{plot_href}}" width="800" height="400" alt="tracking error of trial {{id}}"></a><figcaption>Trial #{{id}} ({{source}}, {{reference}}): RMS {{rms}}, max {{max}}. <a href="{{csv_href}}">signals (CSV)</a></figcaption></figure>
{{/trials}}
</div>
)HTML";

const char* const kDocument = R"HTML(<h1>{{title}}</h1>
{{#subtitle}}<p class="muted">{{subtitle}}</p>{{/subtitle}}
{{#refresh}}<p class="muted noprint">This page refreshes every {{refresh}} s until the job ends.</p>{{/refresh}}
<dl class="facts">
{{#facts}}<dt>{{key}}</dt><dd>{{value}}</dd>
{{/facts}}
</dl>
{{#has_links}}<p class="noprint">{{#links}}<a href="{{href}}">{{text}}</a> · {{/links}}</p>{{/has_links}}
{{#sections}}
<h2>{{heading}}</h2>
{{#text}}<p>{{text}}</p>{{/text}}
{{#has_facts}}<dl class="facts">
{{#facts}}<dt>{{key}}</dt><dd>{{value}}</dd>
{{/facts}}
</dl>{{/has_facts}}
{{#tables}}<table>
<thead><tr>{{#headers}}<th{{#numeric}} class="num"{{/numeric}}>{{text}}</th>{{/headers}}</tr></thead>
<tbody>
{{#rows}}<tr>{{#cells}}<td{{#numeric}} class="num"{{/numeric}}>{{text}}</td>{{/cells}}</tr>
{{/rows}}
</tbody>
</table>
{{#csv_href}}<p class="noprint"><a href="{{csv_href}}">download as CSV</a></p>{{/csv_href}}
{{/tables}}
{{#figures}}<figure><a href="{{large_href}}"><img src="{{src}}" width="{{width}}" height="{{height}}" alt="{{alt}}"></a>
<figcaption>{{caption}} <a href="{{large_href}}">Larger rendering</a>{{#data_href}} · <a href="{{data_href}}">data</a>{{/data_href}}.</figcaption></figure>
{{/figures}}
{{/sections}}
)HTML";

const char* const kMessage = R"HTML(<h1>{{title}}</h1>
<p>{{message}}</p>
<p><a href="/reports">Back to the tuning history</a></p>
)HTML";

const char* const kLogin = R"HTML(<h1>Log in</h1>
{{#message}}<p class="message" role="alert">{{message}}</p>{{/message}}
<form method="post" action="/login">
<p><label for="token">Token</label>
<input id="token" name="token" type="password" size="60" autocomplete="current-password" required autofocus></p>
<input type="hidden" name="next" value="{{next}}">
<p><button type="submit">Log in</button></p>
</form>
<p>A token comes from an administrator: <code>fftuned token create --user NAME --role read</code>. In the browser it is good for
reading the reports; scripts send it as <code>Authorization: Bearer …</code>.</p>
)HTML";

}  // namespace fftune::report::templates
