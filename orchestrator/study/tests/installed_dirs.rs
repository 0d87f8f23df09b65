//! The study's search path with the program's own folders declared (as the Python package
//! does) and without (the command line). One test: the declaration is once per process.

use std::path::PathBuf;

use ce150_study::locate;

#[test]
fn declared_folders_replace_the_executables_and_nothing_else_changes() {
    let explicit = vec![PathBuf::from("/explicit/a"), PathBuf::from("/explicit/b")];
    let exe_dir = std::env::current_exe()
        .unwrap()
        .parent()
        .unwrap()
        .to_path_buf();

    // The command line's path: explicit, the executable's folder, fmu/ beside it, here.
    let mut cli = explicit.clone();
    cli.extend([exe_dir.clone(), exe_dir.parent().unwrap().join("fmu")]);
    cli.push(PathBuf::from("."));
    assert_eq!(locate::search_path(&explicit), cli);
    assert_eq!(locate::installed_dirs(), cli[2..4]);

    // Declared folders take the executable's place; explicit folders still come first and the
    // current folder last.
    let data = tempfile::tempdir().unwrap();
    std::fs::write(data.path().join("ce150-mine.ssd"), "<not read here/>").unwrap();
    locate::set_installed_dirs(vec![data.path().to_path_buf()]).unwrap();
    assert_eq!(
        locate::search_path(&explicit),
        [
            explicit[0].clone(),
            explicit[1].clone(),
            data.path().to_path_buf(),
            PathBuf::from(".")
        ]
    );
    assert_eq!(
        locate::find_system("mine", &locate::search_path(&[])).unwrap(),
        data.path().join("ce150-mine.ssd")
    );
    assert_eq!(
        locate::controllers(&locate::search_path(&[])),
        ["mine"].map(String::from)
    );
    // The executable's folder is no longer searched, nor named in the refusal.
    let refusal = locate::find_system("absent", &locate::search_path(&[]))
        .unwrap_err()
        .to_string();
    assert!(
        refusal.contains(&data.path().display().to_string()),
        "{refusal}"
    );
    assert!(
        !refusal.contains(&exe_dir.display().to_string()),
        "{refusal}"
    );

    // Declaring the same folders again is a no-op; other folders are refused.
    locate::set_installed_dirs(vec![data.path().to_path_buf()]).unwrap();
    let again = locate::set_installed_dirs(vec![PathBuf::from("/elsewhere")]).unwrap_err();
    assert!(again.to_string().contains("already declared"), "{again}");
    assert_eq!(locate::installed_dirs(), [data.path().to_path_buf()]);
}
