# One rule per figure: each figure's caption is its own file in workflow/report/.
for _figure, (_study, _) in FIGURES.items():

    rule:
        name:
            f"figure_{_figure}"
        input:
            data=f"results/{_study}.nc",
            code=code_of("figure"),
        output:
            png=report(f"results/figures/{_figure}.png", caption=f"../report/{_figure}.rst",
                       category="Figures"),
            pdf=f"results/figures/{_figure}.pdf",
        log:
            f"logs/figures/{_figure}.log",
        params:
            figure=_figure,
        localrule: True
        script:
            "../scripts/figure.py"
